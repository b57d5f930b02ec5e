"""`waa sft export` on a real scripted lift episode."""

import json
import shutil

import pytest
from PIL import Image

from waa.models.tool_calls import text_calls
from waa.traces.reader import EpisodeTrace
from waa.train.errors import ExportError
from waa.train.export import ExportConfig, export, parse_ranges


def rows(dataset, split="train"):
    from datasets import load_from_disk

    return load_from_disk(str(dataset / "hf"))[split]


def test_user_text_and_image_as_recorded(dataset, lift_run):
    """Every example's user text equals the recorded request's; exactly one image per Canvas, the turn's own."""
    trace = EpisodeTrace.open(lift_run)
    data = rows(dataset)
    assert len(data) == len(trace)  # a clean scripted lift: every turn kept
    for r in data:
        turn = trace.turn(r["turn"])
        user = json.loads(r["messages"])[-1]["content"]
        recorded = turn.input["messages"][-1]["content"]
        assert [p["text"] for p in user if p["type"] == "text"] == [p["text"] for p in recorded if p["type"] == "text"]
        assert sum(p["type"] == "image" for p in user) == len(r["images"]) == 1
        with Image.open(lift_run / turn.canvas) as canvas:
            assert r["images"][0].convert("RGB").tobytes() == canvas.convert("RGB").tobytes()


def test_targets_are_calls_our_backend_parses(dataset, lift_run):
    """Targets are `<tool_call>` blocks that waa.models.tool_calls reads back to the executed call; no teacher text."""
    trace = EpisodeTrace.open(lift_run)
    for r in rows(dataset):
        rest, calls = text_calls(r["target"])
        call = trace.turn(r["turn"]).call
        assert rest == "" and len(calls) == 1
        assert (calls[0].name, calls[0].arguments) == (call["name"], call["arguments"])
        assert "OBSERVED" not in r["target"] and "INTENT" not in r["target"]


def test_sharegpt_files_and_card(dataset):
    """ShareGPT file with one <image> per entry, its dataset_info.json entry, and the card's figures."""
    info = json.loads((dataset / "dataset_info.json").read_text())
    entry = info["waa_pilot_train"]
    data = json.loads((dataset / entry["file_name"]).read_text())
    assert entry["formatting"] == "sharegpt" and entry["columns"]["images"] == "images"
    for ex in data:
        assert ex["messages"][0]["content"].count("<image>") == len(ex["images"]) == 1
        assert (dataset / ex["images"][0]).is_file()
        assert ex["messages"][1]["role"] == "function_call"
        assert json.loads(ex["tools"]) and ex["system"]
    card = json.loads((dataset / "card.json").read_text())
    train = card["splits"]["train"]
    assert train["examples"] == len(data) == sum(train["per_tool"].values())
    assert train["tokens"]["min"] > 0 and card["privileged_episodes"] == 1
    assert "Privileged" in (dataset / "README.md").read_text()


def test_refused_calls_and_failures_are_absent(lift_run, tmp_path):
    """A refused call added to the trace is not exported; an unsuccessful episode yields nothing."""
    edited = tmp_path / "edited"
    shutil.copytree(lift_run, edited)
    lines = (edited / "turns.jsonl").read_text().splitlines()
    refused = json.loads(lines[0])
    refused.update(
        turn=99,
        call={"name": "grab_it", "arguments": {}, "class": None, "error": "unknown function"},
        feedback={"ok": False, "message": "unknown function grab_it"},
    )
    (edited / "turns.jsonl").write_text("\n".join([*lines, json.dumps(refused)]) + "\n")
    failed = tmp_path / "failed"
    shutil.copytree(lift_run, failed)
    ep = json.loads((failed / "episode.json").read_text())
    ep["outcome"]["success"] = False
    (failed / "episode.json").write_text(json.dumps(ep))
    s = export(ExportConfig(runs=[str(edited), str(failed)], out=str(tmp_path / "ds")))
    assert s.episodes_skipped == 1 and s.examples["train"] == len(lines)
    assert "grab_it" not in (tmp_path / "ds" / "waa_pilot_train.json").read_text()


def test_split_by_init_range(lift_run, tmp_path):
    """An init outside the in-domain ranges lands in the ood split."""
    s = export(ExportConfig(runs=[str(lift_run)], out=str(tmp_path / "ds"), in_domain="5-9"))
    assert s.examples == {"train": 0, "ood": len(EpisodeTrace.open(lift_run))}
    assert len(rows(tmp_path / "ds", "ood")) == s.examples["ood"]


def test_keep_reasoning_flag(lift_run, tmp_path):
    """--keep-reasoning puts the teacher's text before the call."""
    export(ExportConfig(runs=[str(lift_run)], out=str(tmp_path / "ds"), keep_reasoning=True))
    targets = [r["target"] for r in rows(tmp_path / "ds")]
    assert all("INTENT" in t and text_calls(t)[1] for t in targets)


def test_bad_input_is_refused(tmp_path, lift_run):
    """No episodes, a bad range or a non-empty output folder each get a clear error."""
    with pytest.raises(ExportError, match="no episode folders"):
        export(ExportConfig(runs=[str(tmp_path)], out=str(tmp_path / "ds")))
    with pytest.raises(ExportError, match="bad init range"):
        parse_ranges("3-1")
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "x").write_text("keep me")
    with pytest.raises(ExportError, match="--overwrite"):
        export(ExportConfig(runs=[str(lift_run)], out=str(tmp_path / "full")))
    assert (tmp_path / "full" / "x").read_text() == "keep me"


def test_recovery_segments_listed_for_review(lift_run, tmp_path):
    """After an empty grasp, the following turns are left out, or with --recovery kept and listed in recovery.jsonl."""
    edited = tmp_path / "edited"
    shutil.copytree(lift_run, edited)
    turns = [json.loads(line) for line in (edited / "turns.jsonl").read_text().splitlines()]
    close = next(t for t in turns if t["call"]["name"] == "close_gripper")
    close["feedback"]["data"]["empty"] = True
    (edited / "turns.jsonl").write_text("".join(json.dumps(t) + "\n" for t in turns))
    after = [t["turn"] for t in turns if t["turn"] > close["turn"]]
    clean = export(ExportConfig(runs=[str(edited)], out=str(tmp_path / "clean")))
    assert clean.examples["train"] == close["turn"] - 1 and clean.recovery_examples == 0
    kept = export(ExportConfig(runs=[str(edited)], out=str(tmp_path / "rec"), recovery=True))
    listed = [json.loads(line) for line in (tmp_path / "rec" / "recovery.jsonl").read_text().splitlines()]
    assert [r["turn"] for r in listed] == after and {r["segment"] for r in listed} == {"empty_grasp"}
    assert kept.recovery_examples == len(after)
    assert json.loads((tmp_path / "rec" / "card.json").read_text())["splits"]["train"]["recovery_examples"] == len(
        after
    )
