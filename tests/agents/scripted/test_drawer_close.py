"""Tests of the drawer-closing skill's geometry and of the low-drawer family it solves."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from waa.agents.scripted.articulated import handle_grasp_quat
from waa.agents.scripted.drawer_close import _push_poses, open_by
from waa.agents.scripted.pilot import ScriptedPilot
from waa.episode.loop import run_task
from waa.perception.grounding.sim_names import PRIVILEGED_KEY


def _axes(q) -> np.ndarray:
    return Rotation.from_quat(q).as_matrix()


def test_open_by_measures_against_the_other_drawers_handles():
    """The open drawer stands out beyond the most pushed-in other handle; unknown without one."""
    instances = [
        {"label": "cab/top_drawer_handle", "centroid": [0.68, -0.04, 0.18]},
        {"label": "cab/middle_drawer_handle", "centroid": None},
        {"label": "cab/bottom_drawer_handle", "centroid": [0.70, -0.19, 0.04]},
        {"label": "cab/bottom_drawer", "centroid": [0.70, -0.30, 0.04]},
    ]
    body = {PRIVILEGED_KEY: {"instances": instances}}  # (the detection's scene names are privileged data)
    handle = {"centroid": [0.68, -0.042, 0.18]}
    assert open_by(body, "top", handle, np.array([0.0, 1.0, 0.0])) == pytest.approx(0.148)
    assert open_by({PRIVILEGED_KEY: {"instances": instances[:2]}}, "top", handle, np.array([0.0, 1.0, 0.0])) == 0.2


def test_low_handle_push_poses_leave_out_the_facing_hand():
    """A low handle is not faced with the fingers closing vertically; its first poses reach above the bar."""
    pull = np.array([0.0, -1.0, 0.0])
    high = _push_poses(pull, 0.05, lean=False, low=False)
    low = _push_poses(pull, 0.05, lean=False, low=True)
    facing = handle_grasp_quat(pull)
    assert any(np.allclose(q, facing) for q, _, _ in high)
    assert not any(np.allclose(q, facing) for q, _, _ in low)
    assert low[0][1][2] > 0.02 and "above the handle" in low[0][2]
    leaning = _push_poses(pull, 0.05, lean=True, low=True)
    tool_z = [_axes(q)[:, 2] for q, _, _ in leaning]
    assert all(z[2] < 0 for z in tool_z) and any(z @ -pull > 0.4 for z in tool_z)  # down, and into the cabinet


@pytest.mark.slow
def test_scripted_pilot_closes_the_low_bottom_drawer(tmp_path):
    """'close the bottom drawer' (libero/90/22, init 2, a bowl in front): pushed in with the hand pointing down."""
    res = run_task("libero/90/22", 2, ScriptedPilot(), tmp_path / "ep")
    assert res.success, res.failure_reason
