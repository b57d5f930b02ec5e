"""Tests of the drawer hook's geometry and of the families it solves (a low drawer, a pull that slipped)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from waa.agents.scripted.drawer_hook import OPEN_TRAVEL, hook_point, hook_quat
from waa.agents.scripted.pilot import ScriptedPilot
from waa.episode.loop import run_task

# a bottom drawer's handle as detected: bar and standoffs, 3.2 cm deep, on a cabinet face at y = -0.222
_BOX = [[0.618, -0.222, 0.0286], [0.7057, -0.1898, 0.0428]]


def _axes(q) -> np.ndarray:
    return Rotation.from_quat(q).as_matrix()


def test_hook_quat_points_down_into_the_cabinet_with_the_fingers_along_the_bar():
    """For a pull along +y the tool points down and towards -y by the lean; the fingers close along x."""
    for tilt in (40.0, 50.0, 60.0):
        R = _axes(hook_quat([0.0, 1.0, 0.0], tilt))
        t = np.radians(tilt)
        np.testing.assert_allclose(R[:, 2], [0.0, -np.sin(t), -np.cos(t)], atol=1e-9)
        assert abs(R[0, 0]) == pytest.approx(1.0)
    R = _axes(hook_quat([-1.0, 0.0, 0.0], 50.0))  # a cabinet facing -x: the tool leans towards +x
    assert R[0, 2] > 0.7 and R[2, 2] < -0.6 and abs(R[1, 0]) == pytest.approx(1.0)


def test_hook_point_lies_in_the_gap_behind_the_bar_just_above_it():
    """The fingertips go a quarter of the handle's depth in front of the drawer face, at the box's middle
    across the pull, the rise above the bar's top; the pull's sign picks the face."""
    pt = hook_point(_BOX, [0.0, 1.0, 0.0], gap=0.25, rise=0.006)
    np.testing.assert_allclose(pt, [0.66185, -0.222 + 0.25 * 0.0322, 0.0488], atol=1e-9)
    flipped = [[-0.7057, 0.1898, 0.0286], [-0.618, 0.222, 0.0428]]  # the same handle on a face towards -y
    back = hook_point(flipped, [0.0, -1.0, 0.0], gap=0.25, rise=0.006)
    np.testing.assert_allclose(back[1], 0.222 - 0.25 * 0.0322, atol=1e-9)


def _drawer_qpos(task: str, init: int, folder, joint: str) -> float:
    from waa.world import make_world

    w = make_world(task, init)
    j = mujoco.mj_name2id(w.model, mujoco.mjtObj.mjOBJ_JOINT, joint)
    state = np.load(folder / "states" / "final.npz")["mujoco"]
    return float(state[1 + w.model.jnt_qposadr[j]])


@pytest.mark.slow
def test_scripted_pilot_opens_the_bottom_drawer_by_hooking_its_handle(tmp_path):
    """'open the bottom drawer of the cabinet' (libero_pro/goal_task/0 at init 12, which no tuning read):
    the handle 3 cm above the table has no grasp; hooked, the drawer is out past LIBERO's open threshold."""
    res = run_task("libero_pro/goal_task/0", 12, ScriptedPilot(), tmp_path / "ep")
    assert res.success, res.failure_reason
    assert _drawer_qpos("libero_pro/goal_task/0", 12, res.folder, "wooden_cabinet_1_bottom_level") < -0.14


@pytest.mark.slow
def test_scripted_pilot_opens_the_middle_drawer_past_what_it_sees(tmp_path):
    """'open the middle layer of the drawer' (libero_pro/goal_swap/0 at init 15, which no tuning read):
    the pilot ends only once the handle is seen out by the open travel, and the benchmark agrees."""
    res = run_task("libero_pro/goal_swap/0", 15, ScriptedPilot(), tmp_path / "ep")
    assert res.success, res.failure_reason
    assert _drawer_qpos("libero_pro/goal_swap/0", 15, res.folder, "wooden_cabinet_1_middle_level") < -OPEN_TRAVEL + 0.01
