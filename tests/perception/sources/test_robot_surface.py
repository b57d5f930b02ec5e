"""Tests of the forward-kinematics robot surface samples."""

import numpy as np
import pytest

from waa.perception.errors import PerceptionError
from waa.perception.sources.robot_surface import RobotSurface, near_surface
from waa.world import make_world


@pytest.fixture(scope="module")
def world():
    w = make_world("robosuite/lift", 0)
    yield w
    w.close()


@pytest.fixture(scope="module")
def surface(world):
    return RobotSurface(world.model, world.robot_geom, world.T_base_world)


def test_hand_samples_surround_the_tcp(surface, world):
    """Gripper samples lie within 15 cm of the finger-pad midpoint, the nearest within 5 cm."""
    hand = surface.points(world.data, hand_only=True)
    tcp = world.robot_state().tcp_position
    d = np.linalg.norm(hand - tcp, axis=1)
    assert len(hand) > 1000 and d.max() < 0.15 and d.min() < 0.05


def test_points_at_current_configuration_match_live_kinematics(surface, world):
    """FK on the private copy at the current joints reproduces the live samples."""
    q = world.robot_state().joint_positions
    a = surface.points(world.data)
    b = surface.points_at(world.data.qpos, world.arm_qpos_adr, q)
    assert np.abs(a - b).max() < 1e-4  # the live state is one integration step past its kinematics


def test_points_at_another_configuration_moves_the_hand_not_the_world(surface, world):
    """A turned wrist joint moves the hand samples and leaves the world's state untouched."""
    q = world.robot_state().joint_positions.copy()
    before = world.data.qpos.copy()
    q[0] += 0.3
    moved = surface.points_at(world.data.qpos, world.arm_qpos_adr, q, hand_only=True)
    now = surface.points(world.data, hand_only=True)
    assert np.linalg.norm(moved - now, axis=1).mean() > 0.05
    assert np.array_equal(world.data.qpos, before)


def test_bad_configuration_is_rejected(surface, world):
    """A configuration with the wrong length or NaNs is refused with a clear error."""
    with pytest.raises(PerceptionError, match="7 finite joint angles"):
        surface.points_at(world.data.qpos, world.arm_qpos_adr, [0.0] * 6)


def test_near_surface_radius():
    """near_surface flags exactly the points within the radius of the samples."""
    surf = np.zeros((1, 3))
    pts = np.array([[0.005, 0, 0], [0.02, 0, 0], [1.0, 1.0, 1.0]])
    assert near_surface(pts, surf, 0.01).tolist() == [True, False, False]
    assert not near_surface(pts, surf, 0.0).any()  # radius 0: nothing is near


def test_hand_samples_cover_the_mesh_evenly(surface, world):
    """Almost no spot of the hand's largest mesh is farther than the nominal spacing from a sample
    (plain uniform samples leave ~3 % of it so: the gaps a splat does not close)."""
    import mujoco
    from scipy.spatial import cKDTree

    from waa.perception.sources.robot_surface import mesh_area, sample_mesh

    m = world.model
    hand = [g for g in np.unique(surface.geom_of) if (m.geom(g).name or "").startswith("gripper0_")]
    g = max(hand, key=lambda g: int(np.sum(surface.geom_of == g)))
    assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH
    mesh = int(m.geom_dataid[g])
    samples = surface.local[surface.geom_of == g]
    spacing = np.sqrt(mesh_area(m, mesh) / len(samples))
    probes = sample_mesh(m, mesh, 20_000, np.random.default_rng(7))
    d, _ = cKDTree(samples).query(probes)
    assert np.mean(d > spacing) < 0.01


def test_distance_is_exact_to_the_samples_within_the_radius(surface, world):
    """The per-geom distance query equals a tree over the posed samples, ``inf`` beyond the radius."""
    from scipy.spatial import cKDTree

    samples = surface.points(world.data)
    rng = np.random.default_rng(1)
    near = samples[rng.choice(len(samples), 3000)] + rng.normal(0.0, 0.006, (3000, 3))
    far = rng.uniform(samples.min(axis=0) - 0.2, samples.max(axis=0) + 0.2, (3000, 3))
    points = np.concatenate([near, far])
    radius = 0.01
    got = surface.distance(world.data, points, radius)
    want, _ = cKDTree(samples).query(points, distance_upper_bound=radius)
    assert np.array_equal(np.isfinite(got), np.isfinite(want)) and np.isfinite(got).sum() > 1000
    assert np.allclose(got[np.isfinite(got)], want[np.isfinite(want)], atol=1e-9)
