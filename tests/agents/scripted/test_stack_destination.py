"""A stack that has to be moved is built where it belongs (LIBERO-90 63 / 64), at an init no tuning used."""

import pytest

from waa.agents.scripted.pilot import ScriptedPilot
from waa.episode.loop import run_task


@pytest.mark.slow
@pytest.mark.parametrize("task", ["libero/90/63", "libero/90/64"])
def test_stack_and_place_them_in_the_tray(tmp_path, task):
    """'stack the left bowl on the right bowl and place them in the tray': the base goes to the tray
    first, then the other bowl onto it; 'the left bowl' keeps naming its own bowl after the move."""
    res = run_task(task, 2, ScriptedPilot(), tmp_path / "ep")
    assert res.success, res.failure_reason
