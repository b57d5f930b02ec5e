"""Recovery segments enter a dataset only through a review: listed with their Canvases, decided, then applied."""

import json
import shutil

import pytest

from waa.cli import main
from waa.traces.records import TurnRecord
from waa.train.errors import ExportError
from waa.train.export import ExportConfig, export
from waa.train.review import ReviewRules, default_decision, read_review, segment_id
from waa.train.selection import select_turns


def rows(dataset):
    from datasets import load_from_disk

    return load_from_disk(str(dataset / "hf"))["train"]


@pytest.fixture
def regrasp_run(lift_run, tmp_path):
    """The lift episode with its grasp made empty and a second, holding grasp after it: one recovery segment."""
    edited = tmp_path / "regrasp"
    shutil.copytree(lift_run, edited)
    turns = [json.loads(line) for line in (edited / "turns.jsonl").read_text().splitlines()]
    close = next(t for t in turns if t["call"]["name"] == "close_gripper")
    holding = json.loads(json.dumps(close))
    close["feedback"]["data"]["empty"] = True
    close["feedback"]["message"] = "closed on nothing: <empty> & open again"
    after = [t for t in turns if t["turn"] > close["turn"]]
    holding["turn"] = close["turn"] + 1
    for t in after:
        t["turn"] += 1
    records = [t for t in turns if t["turn"] <= close["turn"]] + [holding] + after
    (edited / "turns.jsonl").write_text("".join(json.dumps(t) + "\n" for t in records))
    return edited, close["turn"], holding["turn"]


def test_segments_are_listed_for_review_and_left_out_until_accepted(regrasp_run, tmp_path, capsys):
    """Without a review the segment is pending: its turns are not examples, review.json and the page list it."""
    run, opened, regrasp = regrasp_run
    s = export(ExportConfig(runs=[str(run)], out=str(tmp_path / "ds")))
    assert (s.segments, s.segments_accepted, s.segments_pending, s.recovery_examples) == (1, 0, 1, 0)
    assert [r["turn"] for r in rows(tmp_path / "ds")] == [
        t for t in range(1, regrasp + 2) if t not in (opened, regrasp)
    ]
    (seg,), header = read_review(tmp_path / "ds")
    assert (seg.kind, seg.decision, seg.decided_by, seg.default) == ("empty_grasp", "pending", "", "accept")
    assert seg.why.startswith("resolved in 1 turn(s) after the empty grasp") and header["applied"] == []
    assert [(t.turn, t.role) for t in seg.turns] == [(opened, "opens"), (regrasp, "example")]
    page = (tmp_path / "ds" / "review" / "index.html").read_text()
    for t in seg.turns:
        assert (tmp_path / "ds" / t.canvas).is_file() and t.canvas.removeprefix("review/") in page
    assert "closed on nothing: &lt;empty&gt; &amp; open again" in page and "<empty>" not in page
    card = (tmp_path / "ds" / "README.md").read_text()
    assert f"| {seg.id} | empty_grasp |" in card and "| pending | no |" in card
    assert main(["sft", "review", str(tmp_path / "ds")]) == 0
    out = capsys.readouterr().out
    assert seg.id in out and "default: accept — resolved" in out and "decision: pending" in out


def test_accepted_segment_enters_on_re_export(regrasp_run, tmp_path, capsys):
    """`waa sft review --accept ID` records a person's decision; the export with --review applies it."""
    run, opened, regrasp = regrasp_run
    ds = tmp_path / "ds"
    export(ExportConfig(runs=[str(run)], out=str(ds)))
    (seg,), _ = read_review(ds)
    assert main(["sft", "review", str(ds), "--accept", seg.id]) == 0
    out = capsys.readouterr().out
    assert "decision: accept (by person)" in out and f"--review {ds}/review.json" in out
    argv = ["sft", "export", str(run), "--out", str(ds), "--overwrite", "--review", str(ds / "review.json")]
    assert main(argv) == 0
    marked = {r["turn"]: r["recovery"] for r in rows(ds)}
    assert marked[regrasp] == "empty_grasp" and opened not in marked
    (seg2,), header = read_review(ds)
    assert (seg2.id, seg2.decision, seg2.decided_by, header["applied"]) == (seg.id, "accept", "person", [seg.id])
    assert "| accept (person) | yes |" in (ds / "README.md").read_text()
    assert json.loads((ds / "card.json").read_text())["splits"]["train"]["recovery_examples"] == 1


def test_defaults_reject_and_decisions_file(regrasp_run, tmp_path, capsys):
    """--accept-defaults takes the rule's word for pending segments, --reject overrides, a saved page file merges."""
    run, _, _ = regrasp_run
    ds = tmp_path / "ds"
    export(ExportConfig(runs=[str(run)], out=str(ds)))
    (seg,), _ = read_review(ds)
    assert main(["sft", "review", str(ds), "--accept-defaults"]) == 0
    assert read_review(ds)[0][0].decided_by == "defaults"
    assert main(["sft", "review", str(ds), "--reject", seg.id]) == 0
    assert (read_review(ds)[0][0].decision, read_review(ds)[0][0].decided_by) == ("reject", "person")
    saved = tmp_path / "decisions.json"
    entry = {"id": seg.id, "decision": "accept", "decided_by": "person", "note": "clean regrasp"}
    saved.write_text(json.dumps({"format": "waa-sft-review", "version": 1, "segments": [entry]}))
    assert main(["sft", "review", str(ds), "--decisions", str(saved)]) == 0
    got = read_review(ds)[0][0]
    assert (got.decision, got.note) == ("accept", "clean regrasp")
    capsys.readouterr()
    export(ExportConfig(runs=[str(run)], out=str(ds), overwrite=True, review=str(saved)))
    assert read_review(ds)[1]["applied"] == [seg.id]


def test_decisions_are_not_lost_by_a_plain_re_export(regrasp_run, tmp_path):
    """Replacing a reviewed dataset without --review is refused; --review none discards the decisions on purpose."""
    run, _, _ = regrasp_run
    ds = tmp_path / "ds"
    export(ExportConfig(runs=[str(run)], out=str(ds)))
    (seg,), _ = read_review(ds)
    assert main(["sft", "review", str(ds), "--accept", seg.id]) == 0
    with pytest.raises(ExportError, match="holds 1 review decision"):
        export(ExportConfig(runs=[str(run)], out=str(ds), overwrite=True))
    export(ExportConfig(runs=[str(run)], out=str(ds), overwrite=True, review="none"))
    assert read_review(ds)[0][0].decision == "pending"


def test_review_refusals_are_one_line(regrasp_run, tmp_path, capsys):
    """An unknown segment id, one id both accepted and rejected, a tampered review.json (a bad decision, a Canvas
    path out of the dataset) and a folder without a review each exit 2 with one line."""
    run, _, _ = regrasp_run
    ds = tmp_path / "ds"
    export(ExportConfig(runs=[str(run)], out=str(ds)))
    (seg,), _ = read_review(ds)
    assert main(["sft", "review", str(ds), "--accept", "nope"]) == 2
    assert "no recovery segment 'nope'" in capsys.readouterr().err
    assert main(["sft", "review", str(ds), "--accept", seg.id, "--reject", seg.id]) == 2
    assert "both accepted and rejected" in capsys.readouterr().err
    doc = json.loads((ds / "review.json").read_text())
    doc["segments"][0]["decision"] = "maybe"
    (ds / "review.json").write_text(json.dumps(doc))
    assert main(["sft", "review", str(ds)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "decision must be one of pending, accept, reject, not 'maybe'" in err[0]
    doc["segments"][0]["decision"] = "accept"
    doc["segments"][0]["turns"][0]["canvas"] = "../../elsewhere.png"
    (ds / "review.json").write_text(json.dumps(doc))
    assert main(["sft", "review", str(ds)]) == 2
    assert "'..' is refused in recorded data" in capsys.readouterr().err
    assert main(["sft", "review", str(tmp_path)]) == 2
    assert "has no review.json" in capsys.readouterr().err


def turn(n, name, cls, args=None, ok=True, data=None):
    call = {"name": name, "arguments": args or {}, "class": cls, "error": None}
    return TurnRecord(n, 0.0, "p", call, {"ok": ok, "data": data or {}})


def empty(n):
    return turn(n, "close_gripper", "execution", data={"empty": True})


def holding(n):
    return turn(n, "close_gripper", "execution", data={"empty": False})


@pytest.mark.parametrize(
    ("turns", "decision", "why"),
    [
        ([empty(1), turn(2, "open_gripper", "execution"), holding(3)], "accept", "resolved in 2 turn(s)"),
        ([empty(1), turn(2, "open_gripper", "execution")], "reject", "never resolved"),
        ([empty(1), empty(2), holding(3)], "reject", "1 further failure"),
        ([empty(1), *[turn(n, "rotate_tcp_delta", "execution", {"a": n}) for n in range(2, 9)], holding(9)],
         "reject", "8 turns long"),
        ([empty(1), turn(2, "open_gripper", "execution"), turn(3, "open_gripper", "execution"), holding(4)],
         "reject", "repeats open_gripper"),
    ],
)  # fmt: skip
def test_default_rule(turns, decision, why):
    """Short resolved recoveries are accepted by default; unresolved, floundering, long or repeating ones rejected."""
    (seg,) = select_turns(turns).segments
    got, reason = default_decision(seg, ReviewRules())
    assert got == decision and why in reason


def test_segment_id_is_stable_and_follows_the_calls():
    """The same segment gets the same id; another call inside it gets another id."""
    a = select_turns([empty(1), turn(2, "open_gripper", "execution"), holding(3)]).segments[0]
    b = select_turns([empty(1), turn(2, "open_gripper", "execution"), holding(3)]).segments[0]
    c = select_turns([empty(1), turn(2, "rotate_tcp_delta", "execution"), holding(3)]).segments[0]
    ep = {"task": "robosuite/lift", "init_index": 0}
    assert segment_id(ep, a) == segment_id(ep, b) != segment_id(ep, c)
    assert segment_id(ep, a).startswith("empty_grasp-t001-")
