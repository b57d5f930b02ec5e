"""Every hostile case of the training room, watched: refused in one line, nothing run, nothing outside read."""

import json

import pytest

from tests.hostile import SECRET, Scratch, run_case
from tests.train.hostile_cases import (
    CASES,
    hostile_overwrite,
    linked_episode_folder,
    non_empty_out,
    out_is_input,
    write_episode,
)
from waa.cli import main


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_hostile_case(case, tmp_path):
    """The case's command refuses it (or reads it in part) with no process, pickle, outside read or traceback."""
    outcome = run_case(case, tmp_path)
    assert outcome.problems(case.expect_error) == []
    if case.name.startswith("train/dataset-"):
        assert not (tmp_path / "out" / "adapter").exists()  # refused before anything was written


def test_export_leaves_an_existing_dataset_whole(tmp_path):
    """A refused export into a non-empty folder, with or without --overwrite, leaves its files as they were."""
    for build in (non_empty_out, hostile_overwrite):
        s = Scratch(tmp_path / build.__name__)
        assert main(build(s)) == 2
        assert sorted(p.name for p in (s.out / "ds").iterdir()) == ["keep.txt"]
        assert (s.out / "ds" / "keep.txt").read_text() == "keep me"
        assert not [p for p in s.out.iterdir() if p.name.startswith(".")]  # no staging folder left behind


def test_export_into_its_own_input_keeps_the_traces(tmp_path):
    """--out naming the run folder with --overwrite is refused and the episode stays."""
    s = Scratch(tmp_path)
    assert main(out_is_input(s)) == 2
    assert (s.data / "ep" / "episode.json").is_file() and (s.data / "ep" / "turns.jsonl").is_file()


def test_linked_episode_folder_is_not_exported(tmp_path, capsys):
    """Only the episode inside the run folder is exported; the linked one (holding the secret) is not."""
    s = Scratch(tmp_path)
    assert main(linked_episode_folder(s)) == 0
    card = json.loads((s.out / "ds" / "card.json").read_text())
    assert [src["run_dir"] for src in card["sources"]] == [str((s.data / "ep").resolve())]
    assert SECRET.decode() not in (s.out / "ds" / "waa_pilot_train.json").read_text()


def test_overwrite_replaces_a_dataset_by_a_good_export(tmp_path):
    """--overwrite of an existing dataset by a good export replaces it whole (no file of the old one kept)."""
    s = Scratch(tmp_path)
    write_episode(s.data / "ep")
    (s.out / "ds").mkdir()
    (s.out / "ds" / "stale.txt").write_text("old")
    assert main(["sft", "export", str(s.data), "--out", str(s.out / "ds"), "--overwrite"]) == 0
    names = {p.name for p in (s.out / "ds").iterdir()}
    assert "stale.txt" not in names and {"hf", "images", "card.json", "dataset_info.json"} <= names
    assert not [p for p in s.out.iterdir() if p.name.startswith(".")]
