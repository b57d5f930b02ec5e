"""Shared fixtures of the agent tests."""

from __future__ import annotations

import pytest

from tests.skills.skill_folders import copy_library


@pytest.fixture(scope="session")
def skill_library(tmp_path_factory):
    """A two-skill library whose pick_place states hold Canvas panels captured from a real one-turn scripted
    robosuite/lift episode: grasped has g_side (positive) and g_front (negative), pre_grasp has pre_now."""
    from waa.episode import EpisodeConfig, run_episode
    from waa.skills.capture import CaptureRequest, capture

    tmp = tmp_path_factory.mktemp("skill_library")
    run = tmp / "scripted"
    cfg = EpisodeConfig.from_dict(
        {"task": "robosuite/lift", "init": 0, "out": str(run), "harness": {"control": {"max_turns": 1}}}
    )
    run_episode(cfg, on_turn=None, overwrite=True)
    root = copy_library(tmp)
    states = root / "pick_place" / "states"
    capture(CaptureRequest(run, 1, "contact_side", states / "grasped", "positive", "g_side", "centred"))
    capture(CaptureRequest(run, 1, "contact_front", states / "grasped", "negative", "g_front", "one-sided"))
    capture(CaptureRequest(run, 1, "now", states / "pre_grasp", "positive", "pre_now", "open above"))
    return root
