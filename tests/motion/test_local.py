"""Bounded local motions and the gripper."""

import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from waa.motion.config import MotionBounds
from waa.motion.errors import InvalidTargetError
from waa.motion.local import clamp_rotation, clamp_translation

from .conftest import angle_deg, tcp_rotation

B = MotionBounds()


@pytest.mark.parametrize(
    ("delta", "expected"),
    [
        ([0.10, 0, 0], [0.03, 0, 0]),
        ([0, 0, 0.10], [0, 0, 0.08]),
        ([0, 0, -0.10], [0, 0, -0.03]),
        ([0.06, 0, 0.06], [0.03, 0, 0.03]),
        ([0.0, 0.0, 0.2], [0.0, 0.0, 0.08]),
        ([0.02, -0.01, 0.05], [0.02, -0.01, 0.05]),
        ([0.03, 0.03, 0.0], [0.03 / np.sqrt(2), 0.03 / np.sqrt(2), 0.0]),
        ([0.04, -0.03, 0.0], [0.024, -0.018, 0.0]),
    ],
)
def test_translation_is_shortened_along_its_direction(delta, expected):
    """Oversized displacements are scaled down, keeping their direction."""
    applied, note = clamp_translation(delta, B)
    assert np.allclose(applied, expected)
    assert bool(note) == (not np.allclose(delta, expected))


def test_total_length_is_bounded():
    """An upward diagonal is limited to 8 cm in total."""
    applied, note = clamp_translation([0.02, 0.02, 0.08], B)
    assert np.linalg.norm(applied) == pytest.approx(0.08) and "8 cm in total" in note


def test_rotation_is_clipped():
    """Rotations beyond +-10 degrees are clipped and reported; bad values raise."""
    assert clamp_rotation(-25, B)[0] == -10.0 and clamp_rotation(7, B) == (7.0, "")
    with pytest.raises(InvalidTargetError, match=r"angle_deg must be finite, got inf"):
        clamp_rotation(float("inf"), B)


def test_ten_cm_move_is_shortened_and_orientation_kept(lift, lift_world):
    """A 10 cm request moves 3 cm, is reported, and keeps the tool orientation."""
    st = lift_world.robot_state()
    R0 = tcp_rotation(lift_world)
    rep = lift.move_tcp_delta([0.0, 0.10, 0.0])
    assert rep.executed and "shortened" in rep.note and "shortened" in rep.message
    assert np.allclose(rep.applied, [0.0, 0.03, 0.0])
    moved = lift_world.robot_state().tcp_position - st.tcp_position
    assert np.linalg.norm(moved - [0.0, 0.03, 0.0]) < 0.005
    assert angle_deg(tcp_rotation(lift_world), R0) < 1.0
    json.dumps(rep.to_dict())  # feedback is JSON-serialisable


def test_upward_move_may_reach_eight_cm(lift, lift_world):
    """Upward motion is allowed up to 8 cm."""
    z0 = lift_world.robot_state().tcp_position[2]
    rep = lift.move_tcp_delta([0.0, 0.0, 0.12])
    assert rep.executed and np.allclose(rep.applied, [0, 0, 0.08])
    assert lift_world.robot_state().tcp_position[2] - z0 == pytest.approx(0.08, abs=0.005)


def test_rotation_about_tool_z(lift, lift_world):
    """A 15 degree request turns the tool 10 degrees about its own +Z and keeps the TCP in place."""
    st = lift_world.robot_state()
    R0 = tcp_rotation(lift_world)
    rep = lift.rotate_tcp_delta(15.0)
    assert rep.executed and rep.applied == [10.0] and "clipped" in rep.message
    rel = Rotation.from_matrix(R0.T @ tcp_rotation(lift_world)).as_rotvec(degrees=True)
    assert np.allclose(rel, [0, 0, 10.0], atol=1.5)
    assert np.linalg.norm(lift_world.robot_state().tcp_position - st.tcp_position) < 0.005


def test_move_into_the_table_is_refused(lift, lift_world):
    """Near the table a downward move that would enter it is refused and nothing moves."""
    table_z = lift_world.workspace_center()[2]
    st = lift_world.robot_state()
    p = lift.propose([st.tcp_position[0], st.tcp_position[1] + 0.15, table_z + 0.03])
    assert lift.execute(p).reached
    before = lift_world.data.qpos.copy()
    rep = lift.move_tcp_delta([0.0, 0.0, -0.03])
    assert not rep.executed and "table" in rep.message
    assert np.array_equal(lift_world.data.qpos, before)


def test_gripper_closing_on_nothing_is_detected(lift):
    """Closing an empty gripper reports 'closed on nothing'; opening reports a wide opening."""
    closed = lift.close_gripper()
    assert closed.empty and closed.holding is None and "nothing" in closed.message
    opened = lift.open_gripper()
    assert not opened.empty and opened.opening > 0.06
    assert "holding" not in closed.to_dict() and json.dumps(opened.to_dict())


def test_tool_frame_move_goes_along_the_approach_axis(lift, lift_world):
    """A tool-frame +Z move of 2 cm moves the TCP along the tool's approach axis."""
    st = lift_world.robot_state()
    axis = tcp_rotation(lift_world)[:, 2]
    rep = lift.move_tcp_delta([0.0, 0.0, 0.02], frame="tool")
    assert rep.executed
    moved = lift_world.robot_state().tcp_position - st.tcp_position
    assert np.linalg.norm(moved - 0.02 * axis) < 0.004


@pytest.mark.parametrize(
    ("delta", "frame", "message"),
    [
        ("up", "base", r"delta_xyz_m must be 3 numbers \(metres\), got 'up'"),
        ([0, 0, 0.01], "world", r"frame must be 'base' or 'tool', got 'world'"),
        ([0, 0], "base", r"delta_xyz_m must be 3 finite numbers \(metres\), got \[0, 0\]"),
    ],
    ids=["text-delta", "unknown-frame", "two-numbers"],
)
def test_bad_local_requests_are_rejected(lift, lift_world, delta, frame, message):
    """Malformed deltas or frames raise InvalidTargetError and nothing moves."""
    before = lift_world.data.qpos.copy()
    with pytest.raises(InvalidTargetError, match=message):
        lift.move_tcp_delta(delta, frame=frame)
    assert np.array_equal(lift_world.data.qpos, before)
