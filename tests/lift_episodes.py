"""One scripted robosuite/lift episode, recorded at the control rate or not: the episode room's `--record-steps`
tests and the export room's tests read the same folders (the fixtures are in tests/conftest.py)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from waa.episode.loop import EpisodeResult

HZ = 20.0


def run_lift(folder: Path, hz: float | None) -> EpisodeResult:
    """The scripted pilot on robosuite/lift init 0 into ``folder``, recording steps at ``hz`` (``None``: off)."""
    from waa.agents.pilot import make_pilot
    from waa.episode.config import EpisodeConfig
    from waa.episode.loop import run_task

    config = EpisodeConfig.from_dict({"record_steps": {"hz": hz}})
    return run_task("robosuite/lift", 0, make_pilot("scripted"), folder, config=config)
