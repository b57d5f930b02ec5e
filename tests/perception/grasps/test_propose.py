"""Tests for grasp proposals: real scenes (robosuite lift, LIBERO-Pro goal) and synthetic points."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tests.perception.grasps.scenes import assert_matches_reference, box_points, dish_points, synthetic_region, table
from waa.perception.grasps.candidates import footprint
from waa.perception.grasps.gripper_model import GripperModel, in_box
from waa.perception.grasps.propose import GraspConfig, NoGraspError, propose_grasps
from waa.perception.grounding.base import EmptyRegionError, make_grounding
from waa.world import make_world

GOAL = "libero_pro/goal_task/0"


@pytest.fixture(scope="module")
def lift():
    w = make_world("robosuite/lift", 0)
    yield w
    w.close()


@pytest.fixture(scope="module")
def goal():
    w = make_world(GOAL, 0)
    yield w
    w.close()


@pytest.fixture(scope="module")
def grounding():
    return make_grounding("sim")


def _scene_cloud(world):
    """An independent labelled scene cloud (the world's own fusion cameras), for checking."""
    oracle = world.privileged("test")
    return oracle.labelled_point_cloud(world.fusion_cameras(192), voxel=0.003)


def _assert_valid(world, region, seeds):
    """Every seed fits the opening and its fingers and hand hold no other scene point."""
    cfg = GraspConfig()
    assert seeds, "no seeds"
    cloud = _scene_cloud(world)
    names = cloud.label_names
    own = names.index(region.label.split("/")[0])
    robot = names.index("robot")
    # label -1: pixels that show no geom (robosuite's rendered grip-site marker)
    others = cloud.points[(cloud.labels != own) & (cloud.labels != robot) & (cloud.labels >= 0)]
    mine = cloud.points[cloud.labels == own]
    g = cfg.gripper
    for s in seeds:
        assert cfg.min_width <= s.width <= g.max_opening - 2 * cfg.width_margin
        R = Rotation.from_quat(s.quat_xyzw).as_matrix()
        assert np.allclose(R[:, 2], s.approach) and np.allclose(R[:, 0], s.closing)
        q = (others - s.position) @ R
        for box in [*g.body_boxes(), g.gap_box()]:
            assert not in_box(q, box).any(), f"{s.description} hits the scene"
        if region.kind == "object":  # (a part's own fixture is in `others` already)
            qo = (mine - s.position) @ R
            assert not any(in_box(qo, b).any() for b in g.body_boxes()), f"{s.description} cuts the object"


def test_tool_convention_matches_the_robot(lift):
    """At home the robot's tool +Z points down and its pads lie along tool X, as seeds assume."""
    state = lift.robot_state()
    R = Rotation.from_quat(state.tcp_quat_xyzw).as_matrix()
    assert R[:, 2] @ [0, 0, -1] > 0.98
    pads = lift.to_base(lift.data.geom_xpos[lift.pad_geom_ids])
    along = (pads[1] - pads[0]) / np.linalg.norm(pads[1] - pads[0])
    assert abs(along @ R[:, 0]) > 0.99


def test_lift_cube_top_down_centred(lift, grounding):
    """The best top-down cube seed is centred on the cube within 1 cm, fits and is collision-free."""
    region = grounding.detect_region(lift, "red cube", lift.camera("agentview", 256, 256))
    seeds = propose_grasps(region)
    _assert_valid(lift, region, seeds)
    top = [s for s in seeds if s.kind == "top-down"]
    assert top and top[0] is seeds[0]
    p, q = lift.privileged("test").object_pose("cube")
    assert np.linalg.norm(top[0].position[:2] - p[:2]) < 0.01
    assert np.allclose(top[0].approach, [0, 0, -1])
    # closing across two faces, not corner to corner: the yaw follows the cube's own
    cube_yaw = np.rad2deg(Rotation.from_quat(q).as_euler("xyz")[2])
    diff = (top[0].yaw_deg - cube_yaw) % 90.0
    assert min(diff, 90.0 - diff) < 8.0
    assert 0.035 < top[0].width < 0.05 and "top-down" in top[0].description


def test_bowl_is_pinched_at_the_rim(goal, grounding):
    """A bowl (too wide for the gripper) gets rim pinches, all fitting and collision-free."""
    region = grounding.detect_region(goal, "black bowl", goal.camera("agentview", 256, 256))
    seeds = propose_grasps(region)
    _assert_valid(goal, region, seeds)
    centre = footprint(region.points).centre
    for s in seeds:
        assert s.kind == "rim" and s.width < 0.03
        assert np.linalg.norm(s.position[:2] - centre) > 0.035  # on the rim, not the middle


def test_box_and_bottle(goal, grounding):
    """A flat box and a bottle get valid grasps; the box's pinch spans at least its short side."""
    view = goal.camera("agentview", 256, 256)
    box = grounding.detect_region(goal, "cream cheese", view)
    seeds = propose_grasps(box)
    _assert_valid(goal, box, seeds)
    # (here the 20 cm wide hand would hit the bowl beside the box when closing across its
    # short side, so the sampler rightly picks a diagonal pinch)
    assert all(0.040 < s.width < 0.067 and s.kind == "top-down" for s in seeds)
    bottle = grounding.detect_region(goal, "wine bottle", view)
    _assert_valid(goal, bottle, propose_grasps(bottle))


def test_drawer_handle_horizontal_pinch(goal, grounding):
    """The top drawer's handle is approached horizontally and pinched vertically."""
    region = grounding.detect_region(goal, "top drawer handle", goal.camera("agentview", 256, 256))
    seeds = propose_grasps(region)
    _assert_valid(goal, region, seeds)
    s = seeds[0]
    assert s.kind == "side" and abs(s.approach[2]) < 0.05 and abs(s.closing[2]) > 0.95


def test_real_scenes_match_the_reference(lift, goal, grounding):
    """On real regions (a cube, a bowl, a drawer handle) the seeds are those of the per-candidate reference."""
    cube = grounding.detect_region(lift, "red cube", lift.camera("agentview", 256, 256))
    assert assert_matches_reference(cube)[0].kind == "top-down"
    view = goal.camera("agentview", 256, 256)
    bowl = grounding.detect_region(goal, "black bowl", view)
    assert assert_matches_reference(bowl)[0].kind == "rim"
    handle = grounding.detect_region(goal, "top drawer handle", view)
    assert assert_matches_reference(handle)[0].kind == "side"


def test_synthetic_box_is_deterministic_and_aligned():
    """A rotated 4 cm box: the same seeds every time, closing across its faces, centred."""
    c = np.array([0.55, 0.05, 0.0])
    obj = box_points(c, (0.04, 0.04, 0.05), 30.0)
    region = synthetic_region(obj, table(c))
    a, b = propose_grasps(region), propose_grasps(region)
    assert [s.description for s in a] == [s.description for s in b]
    assert all(np.allclose(s.position, t.position) for s, t in zip(a, b, strict=True))
    best = a[0]
    assert best.kind == "top-down" and np.linalg.norm(best.position[:2] - c[:2]) < 0.003
    assert min(abs(best.yaw_deg - 30.0), abs(best.yaw_deg - 120.0)) < 2.0
    assert abs(best.width - 0.04) < 0.004


def test_too_wide_and_blocked_are_refused():
    """A slab wider than the opening, or a box walled in, gets a NoGraspError with the reasons."""
    c = np.array([0.55, 0.0, 0.0])
    slab = synthetic_region(box_points(c, (0.2, 0.2, 0.05), 0.0, 0.006), table(c))
    with pytest.raises(NoGraspError, match="wider than"):
        propose_grasps(slab)
    box = box_points(c, (0.04, 0.04, 0.05), 0.0)
    wall = box_points(c, (0.07, 0.07, 0.08), 0.0, 0.004)  # a shell around it, open at the top
    wall = wall[wall[:, 2] < 0.079]
    with pytest.raises(NoGraspError, match="collides with the scene"):
        propose_grasps(synthetic_region(box, np.concatenate([table(c), wall])))


def test_bad_regions_and_config():
    """An empty region, a goal region and impossible settings are refused with their errors."""
    empty = synthetic_region(np.zeros((0, 3)), np.zeros((0, 3)))
    with pytest.raises(EmptyRegionError, match="0 visible points"):
        propose_grasps(empty)
    c = np.array([0.55, 0.0, 0.0])
    place = synthetic_region(box_points(c, (0.04, 0.04, 0.05), 0.0), table(c), label="basket_1_contain_region")
    place.kind = "site"
    with pytest.raises(NoGraspError, match="goal region"):
        propose_grasps(place)
    with pytest.raises(ValueError, match="no room"):
        GraspConfig(width_margin=0.04)
    with pytest.raises(ValueError, match="max_opening"):
        GripperModel(max_opening=0.5)


def test_scene_override_ignores_own_points():
    """Scene points given separately are used, minus those on the object itself."""
    c = np.array([0.55, 0.0, 0.0])
    obj = box_points(c, (0.04, 0.04, 0.05), 0.0)
    region = synthetic_region(obj, np.zeros((0, 3)))
    seeds = propose_grasps(region, scene=np.concatenate([table(c), obj]))
    assert seeds and seeds[0].kind == "top-down"
    pre = seeds[0].pregrasp(0.1)
    assert np.allclose(pre - seeds[0].position, [0, 0, 0.1])


def test_flat_dish_gets_edge_pinches_with_the_fingertips_above_the_table():
    """A 14 cm dish with a 1.9 cm rim gets edge pinches: closing radially inside its edge, tips above the table."""
    c = np.array([0.6, 0.0, 0.0])
    floor = table(c, half=0.25)
    floor = floor[np.linalg.norm(floor[:, :2] - c[:2], axis=1) > 0.072]  # the table under the dish is hidden
    seeds = propose_grasps(synthetic_region(dish_points(c), floor, "plate"))
    edges = [s for s in seeds if s.kind == "edge"]
    assert edges, [s.description for s in seeds]
    tip = GripperModel().finger_tip
    for s in edges:
        out = s.position[:2] - c[:2]
        r = float(np.linalg.norm(out))
        assert s.position[2] - tip > 0.0
        assert 0.069 - 0.015 < r < 0.069
        assert abs(s.closing[2]) < 1e-9 and abs(abs(s.closing[:2] @ out) / r - 1.0) < 0.05
    assert min(s.position[2] for s in edges) == edges[0].position[2]  # lowest first: more of the edge between the pads


def test_tilted_rim_pinches_only_for_hollow_objects():
    """A bowl-like shell gets leaning rim pinches; a solid box of the same size gets straight ones only."""
    from waa.perception.grasps.candidates import rim_candidates

    c = np.array([0.55, 0.0, 0.0])
    box = box_points(c, (0.1, 0.1, 0.05), 0.0)
    bowl = np.concatenate([box[box[:, 2] < 0.049], box_points(c + [0, 0, -0.04], (0.09, 0.09, 0.05), 0.0)])
    bowl = bowl[bowl[:, 2] >= 0.0]
    for pts, hollow in ((bowl, True), (box, False)):
        kinds = {k.kind for k in rim_candidates(pts, footprint(pts), 6, (0.0, 0.01), tilts=(30.0,))}
        assert ("tilted-rim" in kinds) is hollow and "rim" in kinds
