"""`waa sft export` on real lift episodes: a scripted one and one piloted through the `openai` pilot."""

import json
import re
import shutil

import pytest
from PIL import Image

from waa.agents.main_prompt import CALL_ONLY_FORMAT
from waa.models.tool_calls import text_calls
from waa.traces.reader import EpisodeTrace
from waa.train.chat_template import tools_block
from waa.train.errors import ExportError
from waa.train.export import ExportConfig, export, parse_ranges

ASKS_REASONING = re.compile(r"\b(OBSERVED|INTENT)\b")


def rows(dataset, split="train"):
    from datasets import load_from_disk

    return load_from_disk(str(dataset / "hf"))[split]


def texts(messages):
    """Every text of a message list (system and user)."""
    out = []
    for m in messages:
        c = m["content"]
        out += [c] if isinstance(c, str) else [p["text"] for p in c if p["type"] == "text"]
    return out


def test_user_text_and_image_as_recorded(dataset, lift_run):
    """The user text is the recorded one but for the closing request (the call alone); one image, the turn's own."""
    trace = EpisodeTrace.open(lift_run)
    data = rows(dataset)
    assert len(data) == len(trace)  # a clean scripted lift: every turn kept
    for r in data:
        turn = trace.turn(r["turn"])
        user = json.loads(r["messages"])[-1]["content"]
        recorded = turn.input["messages"][-1]["content"]
        asked = [p["text"] for p in recorded if p["type"] == "text"]
        assert [p["text"] for p in user if p["type"] == "text"] == [
            t.replace("Reply with OBSERVED / INTENT and exactly", "Reply with exactly") for t in asked
        ]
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


def test_prompt_asks_for_what_the_targets_hold(dataset, lift_run, tmp_path):
    """Call-only targets: no OBSERVED / INTENT asked anywhere, the call-only format instead; --keep-reasoning keeps
    the recorded wording and its targets carry the lines."""
    for r in rows(dataset):
        messages = json.loads(r["messages"])
        assert not any(ASKS_REASONING.search(t) for t in texts(messages))
        assert CALL_ONLY_FORMAT in messages[0]["content"]
    export(ExportConfig(runs=[str(lift_run)], out=str(tmp_path / "ds"), keep_reasoning=True))
    for r in rows(tmp_path / "ds"):
        assert "Reply with OBSERVED / INTENT" in texts(json.loads(r["messages"]))[-1]
        assert "INTENT" in r["target"] and text_calls(r["target"])[1]


def test_sharegpt_files_and_card(dataset):
    """ShareGPT: system text ending with the tools block, no tools column, the target as the assistant turn."""
    info = json.loads((dataset / "dataset_info.json").read_text())
    assert list(info) == ["waa_pilot_train"]  # the empty ood split is not registered
    entry = info["waa_pilot_train"]
    assert entry["formatting"] == "sharegpt" and entry["columns"] == {
        "messages": "messages",
        "system": "system",
        "images": "images",
    }
    data = json.loads((dataset / entry["file_name"]).read_text())
    hf = {r["id"]: r for r in rows(dataset)}
    for ex, r in zip(data, hf.values(), strict=True):
        assert ex["messages"][0]["content"].count("<image>") == len(ex["images"]) == 1
        assert (dataset / ex["images"][0]).is_file()
        assert ex["messages"][1] == {"role": "assistant", "content": r["target"]}
        assert "tools" not in ex
        system = json.loads(r["messages"])[0]["content"]
        assert ex["system"] == system + tools_block(json.loads(r["tools"])) and "# Functions" in ex["system"]
    card = json.loads((dataset / "card.json").read_text())
    train = card["splits"]["train"]
    assert train["examples"] == len(data) == sum(train["per_tool"].values())
    assert train["tokens"]["min"] > 0 and card["privileged_episodes"] == 1
    assert "Privileged" in (dataset / "README.md").read_text()


def test_empty_split_is_neither_written_nor_registered(lift_run, tmp_path):
    """An init outside the in-domain ranges lands in ood; the empty train split has no file and no entry."""
    s = export(ExportConfig(runs=[str(lift_run)], out=str(tmp_path / "ds"), in_domain="5-9"))
    assert s.examples == {"train": 0, "ood": len(EpisodeTrace.open(lift_run))}
    assert len(rows(tmp_path / "ds", "ood")) == s.examples["ood"]
    assert list(json.loads((tmp_path / "ds" / "dataset_info.json").read_text())) == ["waa_pilot_ood"]
    assert not (tmp_path / "ds" / "waa_pilot_train.json").exists()


def test_no_teacher_text_of_earlier_turns_in_any_input(teacher_run, tmp_path):
    """Requests recorded from the `openai` pilot repeat its previous INTENT: no sample input holds any earlier
    turn's OBSERVED / INTENT text (the markers), with or without --keep-reasoning; the card counts the removals."""
    trace = EpisodeTrace.open(teacher_run)
    recorded = [" ".join(texts(trace.turn_messages(t, images=False))) for t in trace]
    assert sum("intent-marker" in t for t in recorded) == len(trace) - 1  # the recorded requests do hold it
    for keep in (False, True):
        out = tmp_path / f"ds_{keep}"
        export(ExportConfig(runs=[str(teacher_run)], out=str(out), keep_reasoning=keep))
        data = rows(out)
        assert len(data) == len(trace)
        for r in data:
            inputs = " ".join(texts(json.loads(r["messages"])))
            assert "marker" not in inputs and "YOUR PREVIOUS INTENT" not in inputs
            assert ("intent-marker" in r["target"]) == keep
            if keep:  # the target's own text only: this turn's
                assert re.findall(r"intent-marker-(\d+)", r["target"]) == [f"{r['turn']:02d}"]
        sharegpt = (out / "waa_pilot_train.json").read_text()
        assert sharegpt.count("observation-marker") == (len(trace) if keep else 0)  # in targets only
        card = json.loads((out / "card.json").read_text())
        assert card["inputs"]["previous_intent_lines"] == len(trace) - 1


def test_earlier_reply_text_elsewhere_leaves_the_example_out(teacher_run, tmp_path):
    """An earlier reply's text found elsewhere in an input (not the known line) drops that example, counted."""
    edited = tmp_path / "edited"
    shutil.copytree(teacher_run, edited)
    lines = [json.loads(x) for x in (edited / "turns.jsonl").read_text().splitlines()]
    part = lines[3]["input"]["messages"][-1]["content"][0]
    part["text"] = "NOTE: the teacher sees observation-marker-01 in every view\n" + part["text"]
    (edited / "turns.jsonl").write_text("".join(json.dumps(x) + "\n" for x in lines))
    s = export(ExportConfig(runs=[str(edited)], out=str(tmp_path / "ds")))
    assert s.examples["train"] == len(lines) - 1
    assert [r["turn"] for r in rows(tmp_path / "ds")] == [t["turn"] for t in lines if t["turn"] != lines[3]["turn"]]
    card = json.loads((tmp_path / "ds" / "card.json").read_text())
    assert card["dropped_turns"] == {"teacher_text_in_input": 1}


def test_unknown_answer_wording_is_refused(lift_run, tmp_path):
    """A prompt that asks for OBSERVED in a wording the export cannot change is refused, naming the example."""
    edited = tmp_path / "edited"
    shutil.copytree(lift_run, edited)
    ep = json.loads((edited / "episode.json").read_text())
    ref = next(iter(ep["prompts"]))
    ep["prompts"][ref] = "Always start with an OBSERVED paragraph.\n\n" + ep["prompts"][ref]
    (edited / "episode.json").write_text(json.dumps(ep))
    with pytest.raises(ExportError, match="asks for OBSERVED in a wording the export does not know"):
        export(ExportConfig(runs=[str(edited)], out=str(tmp_path / "ds")))
    export(ExportConfig(runs=[str(edited)], out=str(tmp_path / "kept"), keep_reasoning=True))  # it asks: targets hold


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
