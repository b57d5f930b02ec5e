"""Libraries: the shipped ones validate, the content hash follows every edit, a broken skill blocks the load."""

from __future__ import annotations

import pytest

from tests.skills.skill_folders import copy_library, replace_in
from waa.skills import SkillLibrary, SkillNotFound, SkillValidationError, load_library
from waa.skills.library import BUILTIN, MANIFEST, builtin_path, check_library, content_hash, resolve, seed_path

SEED_NAMES = {
    "pick_place",
    "place_in_container",
    "open_drawer",
    "close_drawer",
    "push_to_region",
    "stack",
    "restack",
    "recover_empty_grasp",
}


@pytest.mark.parametrize("name", BUILTIN)
def test_every_shipped_library_validates_and_is_text_only(name):
    """Each shipped library has no problem, names itself, and holds no reference image."""
    manifest, skills, problems = check_library(builtin_path(name))
    assert problems == [] and manifest["name"] == name
    lib = SkillLibrary.load(builtin_path(name))
    assert lib.info.hash.startswith("sha256:") and lib.info.skills == len(skills)
    assert all(not s.references() for s in lib.skills.values())


def test_seed_is_the_papers_starting_condition():
    """seed: the tool-API skills, no stove procedure, no state cards and none of the lessons evolution learns."""
    lib = SkillLibrary.load(seed_path())
    assert set(lib.names()) == SEED_NAMES and all(not s.states for s in lib.skills.values())
    text = " ".join(s.text.lower() for s in lib.skills.values())
    for lesson in ("knob", "burner", "stove", "in both contact views", "not the same as the task being done"):
        assert lesson not in text, lesson


def test_expert_keeps_the_fuller_library():
    """expert: every seed skill plus the stove knob, with key-state cards and the knob-versus-burner check."""
    lib = SkillLibrary.load(builtin_path("expert"))
    assert SEED_NAMES | {"turn_stove_knob"} == set(lib.names())
    assert "knob turning alone is only an intermediate cue" in " ".join(lib.get("turn_stove_knob").text.split())


def test_resolve_none_seed_and_paths(tmp_path):
    """--skills none -> no library; seed / expert -> a shipped one; anything else is a path."""
    assert resolve("none") is None and resolve(None) is None and load_library("none") is None
    assert resolve("seed") == seed_path() and resolve("expert") == builtin_path("expert") != seed_path()
    assert resolve(str(tmp_path)) == tmp_path


def test_hash_changes_with_any_edit_and_manifest_gives_name_version(tmp_path):
    """Editing one character changes the content hash; the manifest's name and version are recorded."""
    root = copy_library(tmp_path)
    lib = SkillLibrary.load(root)
    assert (lib.info.name, lib.info.version, lib.info.skills) == ("test-lib", "3", 2)
    before = content_hash(root)
    replace_in(root / "stack" / "SKILL.md", "squarely", "neatly")
    assert content_hash(root) != before
    assert SkillLibrary.load(root).info.hash == content_hash(root)


def test_one_broken_skill_blocks_the_whole_library(tmp_path):
    """A library with one broken skill is not loaded at all (no silent partial library)."""
    root = copy_library(tmp_path)
    replace_in(root / "pick_place" / "SKILL.md", "## Align", "## Aligning")
    with pytest.raises(SkillValidationError, match=r"pick_place/SKILL.md:\d+: unknown section '## Aligning'"):
        SkillLibrary.load(root)


def test_missing_manifest_and_bad_manifest_field(tmp_path):
    """No library.yaml is a problem; an unknown manifest key is located at its line."""
    root = copy_library(tmp_path)
    (root / MANIFEST).unlink()
    with pytest.raises(SkillValidationError, match="missing library.yaml"):
        SkillLibrary.load(root)
    (root / MANIFEST).write_text("name: x\nversion: 1\nowner: me\n")
    with pytest.raises(SkillValidationError, match=r"library.yaml:3: unknown field 'owner'"):
        SkillLibrary.load(root)


def test_get_unknown_skill_suggests_the_closest(tmp_path):
    """An unknown skill id names the nearest skill and the list."""
    lib = SkillLibrary.load(seed_path())
    with pytest.raises(SkillNotFound, match="Did you mean 'stack'"):
        lib.get("stak")
    assert lib.catalogue().count("\n") == len(lib.names()) - 1 and "- stack: " in lib.catalogue()
