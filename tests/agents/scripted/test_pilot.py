"""Tests of the scripted pilot's construction."""

import pytest

from waa.agents.scripted.pilot import ScriptedConfig, ScriptedPilot


def test_scripted_pilot_options_override_its_config():
    """Keyword options set fields of the scripted config and are validated like it."""
    assert ScriptedPilot(max_grasp_seeds=6).config.max_grasp_seeds == 6
    assert ScriptedPilot(ScriptedConfig(release_gap_m=0.02), max_grasp_seeds=2).config.release_gap_m == 0.02
    with pytest.raises(ValueError, match="max_grasp_seeds >= 1"):
        ScriptedPilot(max_grasp_seeds=0)
    with pytest.raises(TypeError, match="nonsense"):
        ScriptedPilot(nonsense=1)
