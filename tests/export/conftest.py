"""Fixtures of the export tests: one scripted lift episode recorded at 20 Hz, and the same without recording."""

from pathlib import Path

import pytest

from waa.agents.pilot import make_pilot
from waa.episode.config import EpisodeConfig
from waa.episode.loop import EpisodeResult, run_task

HZ = 20.0


def run_lift(folder: Path, hz: float | None) -> EpisodeResult:
    """The scripted pilot on robosuite/lift init 0 into ``folder``, recording steps at ``hz`` (``None``: off)."""
    config = EpisodeConfig.from_dict({"record_steps": {"hz": hz}})
    return run_task("robosuite/lift", 0, make_pilot("scripted"), folder, config=config)


@pytest.fixture(scope="session")
def recorded_lift(tmp_path_factory) -> tuple[Path, EpisodeResult]:
    """A lift episode recorded with ``--record-steps 20`` (made once per test session)."""
    folder = tmp_path_factory.mktemp("export") / "lift_rec"
    return folder, run_lift(folder, HZ)


@pytest.fixture(scope="session")
def plain_lift(tmp_path_factory) -> tuple[Path, EpisodeResult]:
    """The same lift episode without recording."""
    folder = tmp_path_factory.mktemp("export") / "lift_plain"
    return folder, run_lift(folder, None)
