"""Tests of the articulated-fixture skills' geometry (drawers, the knob) and drawer episodes."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from waa.agents.scripted.articulated import frame_quat, handle_grasp_quat, pull_direction
from waa.agents.scripted.knob import arc_points, sweep_sign, tangent_step


def _axes(q) -> np.ndarray:
    return Rotation.from_quat(q).as_matrix()


def test_frame_quat_puts_approach_on_tool_z_and_closing_on_tool_x():
    """The tool frame's +Z is the approach and +X the (orthogonalised) closing axis."""
    R = _axes(frame_quat([0, -1, 0], [0.1, 0.2, -1.0]))
    np.testing.assert_allclose(R[:, 2], [0, -1, 0], atol=1e-9)
    np.testing.assert_allclose(R[:, 0], np.array([0.1, 0, -1.0]) / np.linalg.norm([0.1, 0, -1.0]), atol=1e-9)
    assert np.linalg.det(R) == pytest.approx(1.0)


def test_frame_quat_rejects_parallel_axes():
    """A closing axis along the approach cannot define a frame."""
    with pytest.raises(ValueError, match="closing axis"):
        frame_quat([0, 0, 1], [0, 0, 2])


def test_frame_quat_matches_the_home_orientation():
    """Down-pointing tool with fingers closing along base +y is the robot's home pose (up to sign)."""
    home = np.array([0.7071, 0.7071, 0.0, 0.0])
    q = np.array(frame_quat([0, 0, -1], [0, 1, 0]))
    assert abs(float(np.dot(q, home))) == pytest.approx(1.0, abs=1e-3)


def test_handle_grasp_points_into_the_cabinet_with_vertical_fingers():
    """For a pull along +y the tool points along -y and the fingers close vertically."""
    for flip in (False, True):
        R = _axes(handle_grasp_quat([0, 1, 0], flip=flip))
        np.testing.assert_allclose(R[:, 2], [0, -1, 0], atol=1e-9)
        assert abs(R[2, 0]) == pytest.approx(1.0)
    assert _axes(handle_grasp_quat([0, 1, 0]))[2, 0] < 0 < _axes(handle_grasp_quat([0, 1, 0], flip=True))[2, 0]


def test_pull_direction_uses_the_long_handle_axis_and_the_cabinet_side():
    """A handle long along x on the +y face of a cabinet pulls along +y, even with an offset centroid."""
    box = [[0.366, -0.176, 0.17], [0.455, -0.145, 0.185]]
    d = pull_direction(box, [0.44, -0.155, 0.18], [0.403, -0.257, 0.16])
    np.testing.assert_allclose(d, [0, 1, 0], atol=1e-9)
    # a cabinet facing -x with its handle long along y
    box2 = [[0.10, 0.0, 0.1], [0.12, 0.09, 0.11]]
    np.testing.assert_allclose(pull_direction(box2, [0.11, 0.05, 0.1], [0.25, 0.04, 0.1]), [-1, 0, 0], atol=1e-9)


def test_pull_direction_falls_back_to_the_centroid_direction():
    """A square handle box (a rotated cabinet) gives the horizontal cabinet-to-handle direction."""
    box = [[0.0, 0.0, 0.1], [0.05, 0.05, 0.12]]
    d = pull_direction(box, [0.3, 0.4, 0.5], [0.0, 0.0, 0.0])
    np.testing.assert_allclose(d, [0.6, 0.8, 0.0], atol=1e-9)


def test_knob_sweep_sense_and_arc():
    """Turning on sweeps counter-clockwise from above (the joint's +Z sense), off the other way."""
    assert sweep_sign(True) == 1.0 and sweep_sign(False) == -1.0
    c = np.array([0.25, 0.2, 0.03])
    pts = arc_points(c, 0.03, np.pi, sweep_sign(True) * np.pi / 2, np.deg2rad(30))
    assert len(pts) == 3
    np.testing.assert_allclose([np.linalg.norm(p[:2] - c[:2]) for p in pts], 0.03, atol=1e-12)
    # from -x, a counter-clockwise quarter turn ends at -y of the centre
    np.testing.assert_allclose(pts[-1], c + [0, -0.03, 0], atol=1e-12)
    with pytest.raises(ValueError, match=r"radius and step must be positive"):
        arc_points(c, 0.0, 0.0, 1.0, 0.1)


def test_tangent_step_turns_about_the_axis_and_keeps_the_radius():
    """A counter-clockwise step from the -x side moves towards -y; a drifted TCP is pulled back."""
    c = np.array([0.6, 0.13, 0.03])
    d = tangent_step(c, c + [-0.035, 0.0, 0.0], 0.035, sweep_sign(True), 0.02)
    np.testing.assert_allclose(d, [0.0, -0.02, 0.0], atol=1e-12)
    d_off = tangent_step(c, c + [-0.035, 0.0, 0.0], 0.035, sweep_sign(False), 0.02)
    np.testing.assert_allclose(d_off, [0.0, 0.02, 0.0], atol=1e-12)
    d2 = tangent_step(c, c + [-0.05, 0.0, 0.0], 0.035, 1.0, 0.0)
    np.testing.assert_allclose(d2, [0.015, 0.0, 0.0], atol=1e-12)
    with pytest.raises(ValueError, match=r"TCP offset from the knob axis must be a non-zero finite vector"):
        tangent_step(c, c, 0.035, 1.0, 0.02)


@pytest.mark.slow
def test_scripted_pilot_opens_the_top_drawer(tmp_path):
    """Episode: 'open the top layer of the drawer' in goal_swap/3's scene leaves the drawer open."""
    import mujoco

    from waa.agents.scripted.pilot import ScriptedPilot
    from waa.episode.loop import run_task
    from waa.world import make_world

    class OpenOnly(ScriptedPilot):
        def reset(self, instruction: str) -> None:
            super().reset("open the top layer of the drawer")

    pilot = OpenOnly()
    res = run_task("libero_pro/goal_swap/3", 0, pilot, tmp_path / "ep")
    assert pilot.outcome == "done", pilot.outcome
    assert res.turns <= 25
    # the simulator's own drawer joint in the last recorded state: LIBERO counts < -0.14 as open
    w = make_world("libero_pro/goal_swap/3", 0)
    j = mujoco.mj_name2id(w.model, mujoco.mjtObj.mjOBJ_JOINT, "wooden_cabinet_1_top_level")
    last = sorted((res.folder / "states").glob("turn_*.npz"))[-1]
    state = np.load(last)["mujoco"]
    assert state[1 + w.model.jnt_qposadr[j]] < -0.14


@pytest.mark.slow
def test_scripted_pilot_closes_an_open_drawer(tmp_path):
    """'close the top drawer of the cabinet' (libero/90/0, init 4: no tuning used it): the push runs
    as far as the drawer stands open (measured against the closed drawers' handles)."""
    from waa.agents.scripted.pilot import ScriptedPilot
    from waa.episode.loop import run_task

    res = run_task("libero/90/0", 4, ScriptedPilot(), tmp_path / "ep")
    assert res.success, res.failure_reason


def test_touched_ranks_what_refused_poses_touch():
    """Refused push poses name what they touch in their data, most often first, robot and table left out."""
    from waa.agents.scripted.articulated import touched_by_refusals
    from waa.perception.grounding.sim_names import PRIVILEGED_KEY
    from waa.tools import Feedback

    def refused(*pairs):
        listed = [{"robot_part": a, "other": b, "depth_m": 0.001, "self_collision": False} for a, b in pairs]
        return Feedback(
            True, "NOT executable: the hand touches the table", {"feasibility": {PRIVILEGED_KEY: {"contacts": listed}}}
        )

    msgs = [
        refused(("gripper0_rightfinger", "akita_black_bowl_1"), ("robot0_link5", "wine_rack_1")),
        refused(("gripper0_leftfinger", "akita_black_bowl_1"), ("gripper0_right_gripper", "table")),
    ]
    said = touched_by_refusals(msgs)
    assert said == "; in the refused poses the hand touches akita_black_bowl_1, the hand touches wine_rack_1"
    assert touched_by_refusals([]) == ""
