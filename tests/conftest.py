"""Shared test setup: the environment waa needs, set before anything imports mujoco; fixtures several rooms share."""

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
# a handler or episode-loop bug re-raises instead of being reported as a refusal or a failed episode
os.environ.setdefault("WAA_STRICT", "1")

import pytest  # noqa: E402

import waa  # noqa: E402,F401  (configures MUJOCO_GL and LIBERO_CONFIG_PATH)
from tests.lift_episodes import HZ, run_lift  # noqa: E402


@pytest.fixture(scope="session")
def recorded_lift(tmp_path_factory):
    """A scripted lift episode recorded with ``--record-steps 20``: ``(folder, EpisodeResult)``, made once per
    session (the episode room's recording tests and the export room's tests share it)."""
    folder = tmp_path_factory.mktemp("lift") / "lift_rec"
    return folder, run_lift(folder, HZ)


@pytest.fixture(scope="session")
def plain_lift(tmp_path_factory):
    """The same lift episode without recording: ``(folder, EpisodeResult)``."""
    folder = tmp_path_factory.mktemp("lift") / "lift_plain"
    return folder, run_lift(folder, None)
