"""Fixtures of the trace tests."""

import pytest

from waa.traces import BackendUse, EpisodeInfo


@pytest.fixture
def info():
    return EpisodeInfo(
        task="robosuite/lift",
        init_index=0,
        instruction="lift the red cube",
        pilot={"name": "scripted"},
        backends=[BackendUse("point_cloud", "rgbd")],
        config={"max_turns": 50},
        system_prompt="You are the robot.",
    )
