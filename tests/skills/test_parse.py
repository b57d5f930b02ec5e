"""Skill folders are checked completely: every problem with its file and line, never a half-loaded skill."""

from __future__ import annotations

from pathlib import Path

import pytest
from PIL import Image

from tests.skills.skill_folders import copy_library, line_of, replace_in
from waa.skills import SkillValidationError, load_skill
from waa.skills.format import MAX_DESCRIPTION_CHARS, MAX_SECTION_CHARS, REQUIRED_SECTIONS
from waa.skills.frontmatter import write_marked
from waa.skills.parse import parse_skill
from waa.traces.errors import RecordedDataError


def problems_of(folder: Path) -> list:
    out: list = []
    assert parse_skill(folder, out) is None
    return out


def test_a_seed_skill_loads_with_sections_and_states():
    """A shipped skill loads: front matter fields, the four sections in order, its state cards."""
    from waa.skills.library import builtin_path

    s = load_skill(builtin_path("expert") / "pick_place")
    assert s.name == "pick_place" and s.provenance["source"] == "seed"
    assert list(s.sections) == list(REQUIRED_SECTIONS)
    assert set(s.states) == {"pre_grasp", "grasped", "released"}
    assert s.text.startswith("SKILL pick_place (version 1)\nWhen to use: ") and "## Recover" in s.text


def test_missing_field_and_unknown_section_are_located(tmp_path):
    """A removed description and an unknown heading are reported at their file and line, together."""
    skill = copy_library(tmp_path) / "stack"
    md = skill / "SKILL.md"
    replace_in(md, "## Verify", "## Checking")
    replace_in(md, "description: Place one object squarely on top of another so it stays balanced after release.\n", "")
    heading = line_of(md, "## Checking")
    probs = problems_of(skill)
    got = {(p.path, p.line, p.message.split(";")[0]) for p in probs}
    assert (md, heading, "unknown section '## Checking'") in got
    assert any(p.path == md and p.message == "missing field 'description'" for p in probs)
    assert any(p.message == "missing section '## Verify'" for p in probs)
    with pytest.raises(SkillValidationError, match=rf"{md}:{heading}: unknown section"):
        load_skill(skill)


def test_oversized_text_and_fixed_numbers_are_refused(tmp_path):
    """A too-long description or section and a bare '4 cm' are refused with the limit and the fix."""
    skill = copy_library(tmp_path) / "stack"
    md = skill / "SKILL.md"
    replace_in(md, "description: Place one", "description: " + "x" * MAX_DESCRIPTION_CHARS + " Place one")
    replace_in(md, "## Recover\n", "## Recover\n" + "word " * (MAX_SECTION_CHARS // 5 + 10) + "\n")
    replace_in(md, "Lift the held object well above", "Lift the held object 4 cm above")
    probs = [str(p) for p in problems_of(skill)]
    assert any(f"{md}:{line_of(md, 'description:')}: 'description' is" in p and "at most 200" in p for p in probs)
    assert any(f"{md}:{line_of(md, '## Recover')}: section '## Recover' is" in p for p in probs)
    assert any(f"{md}:{line_of(md, '4 cm above')}: '4 cm' is a fixed number" in p for p in probs)


def test_ranges_and_bounds_are_fine(tmp_path):
    """'3-5 cm', 'at most 10 degrees' and 'about 2 cm' pass the wording rule."""
    skill = copy_library(tmp_path) / "stack"
    replace_in(skill / "SKILL.md", "well above", "3-5 cm, at most 10 degrees of turn and about 2 cm above")
    assert load_skill(skill).name == "stack"


def test_bad_yaml_is_located(tmp_path):
    """Broken YAML in the front matter names the line the parser stopped at."""
    skill = copy_library(tmp_path) / "stack"
    md = skill / "SKILL.md"
    replace_in(md, "version: 1", "version: [1")
    (p,) = problems_of(skill)
    assert p.path == md and "not valid YAML" in p.message and p.line >= line_of(md, "version: [1")


def test_state_card_missing_image_and_bad_calibration(tmp_path):
    """A reference whose image is missing, or whose calibration lacks the camera, fails at its line."""
    skill = copy_library(tmp_path) / "stack"
    state = skill / "states" / "stacked"
    Image.new("RGB", (8, 8)).save(state / "ok.png")
    (state / "cal.json").write_text('{"panel": "now", "rect": [0, 0, 8, 8]}')
    data = {
        "id": "stacked",
        "holds": "The top object rests level on the base.",
        "checks": ["Not tilted."],
        "references": [
            {"id": "a", "image": "gone.png", "polarity": "positive", "panel": "now", "calibration": "cal.json"},
            {"id": "b", "image": "ok.png", "polarity": "sideways", "panel": "now", "calibration": "cal.json"},
        ],
    }
    write_marked(state / "STATE.md", data, "")
    card = state / "STATE.md"
    probs = [str(p) for p in problems_of(skill)]
    assert f"{card}:{line_of(card, 'image: gone.png')}: missing image gone.png" in probs
    assert any(p.startswith(f"{card}:{line_of(card, 'polarity: sideways')}: 'polarity' must be one of") for p in probs)
    assert sum("calibration cal.json lacks camera" in p for p in probs) == 2


def test_unreadable_image_is_refused(tmp_path):
    """A reference image that is not an image refuses the skill (recorded data, not an authoring slip), naming it."""
    skill = copy_library(tmp_path) / "stack"
    state = skill / "states" / "stacked"
    (state / "bad.png").write_bytes(b"not a png at all")
    (state / "cal.json").write_text('{"panel": "now", "rect": [0, 0, 8, 8], "camera": null}')
    ref = {"id": "c", "image": "bad.png", "polarity": "negative", "panel": "now", "calibration": "cal.json"}
    write_marked(state / "STATE.md", {"id": "stacked", "holds": "h", "checks": ["c"], "references": [ref]}, "")
    with pytest.raises(RecordedDataError, match=rf"^{state / 'bad.png'}: not a readable image"):
        problems_of(skill)


def test_name_must_match_folder(tmp_path):
    """The skill name equals its folder name (the catalogue id)."""
    skill = copy_library(tmp_path) / "stack"
    replace_in(skill / "SKILL.md", "name: stack", "name: stacking")
    (p,) = problems_of(skill)
    assert "must equal the folder name 'stack'" in p.message and p.line == 2
