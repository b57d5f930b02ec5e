"""The prompt loader: package-data prompts, filled placeholders, clear errors."""

import pytest

from waa.models.prompts import PromptError, load_prompt, prompt_text


def test_main_prompt_carries_the_coordinate_profile():
    """The main prompt states the profile name and sentence, the answer format and the grasp caveat."""
    text = load_prompt(
        "main", profile_name="norm_yx_1000", coordinate_text="Points are [y, x] scaled to 0-1000.", skills_section=""
    )
    assert "DRAG COORDINATES: norm_yx_1000" in text and "Points are [y, x] scaled to 0-1000." in text
    assert "OBSERVED:" in text and "INTENT:" in text and "exactly one function call" in text
    assert "Closing the gripper is not grasping" in text and "{" not in text


def test_missing_prompt_or_field_is_refused():
    """An unknown prompt lists the known ones; a missing placeholder value is named."""
    with pytest.raises(PromptError, match="imagination"):
        prompt_text("nonexistent")
    with pytest.raises(PromptError, match="max_turns"):
        load_prompt("imagination")
    assert "at most 6 turns" in load_prompt("imagination", max_turns="6")
