"""The review of recovery segments: what ``waa sft export`` found, who decided what, and the review page.

The paper trains on clean executions plus *separately reviewed* recovery segments (regrasping
after an empty grasp, revising a blocked plan). A segment therefore enters a dataset only once a
person accepted it:

1. ``waa sft export`` finds every segment (:mod:`waa.train.selection`), gives it a rule-based default
   (:func:`default_decision`: accept a short recovery that resolved without further failure, reject
   the rest, each with the reason) and writes ``review.json`` plus ``review/index.html`` (every turn
   of the segment with its Canvas) into the dataset. Segments nobody decided stay ``pending`` and
   are left out.
2. ``waa sft review DATASET`` lists the segments, takes decisions (``--accept ID``, ``--reject ID``,
   ``--accept-defaults``, or ``--decisions FILE`` saved from the page) and rewrites ``review.json``.
3. ``waa sft export ... --review DATASET/review.json`` applies them: accepted segments enter, the
   card records every segment with its default, its decision and who made it.

A segment's id is a digest of its episode and its calls, so a decision applies to the same segment
in a later export and never to a changed one. ``review.json`` comes from a dataset folder, which may
come from elsewhere: it is read through the resolver and checked field by field.
"""

from __future__ import annotations

import hashlib
import html
import json
import os
import re
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from waa.traces.errors import RecordedDataError
from waa.traces.recorded import RecordedFolder, check_relative
from waa.traces.records import TurnRecord
from waa.train.errors import ReviewError
from waa.train.selection import Segment

REVIEW_FILE = "review.json"
REVIEW_DIR = "review"
FORMAT = "waa-sft-review"
VERSION = 1
DECISIONS = ("pending", "accept", "reject")
#: Who made a decision: nobody yet, a person (one by one), a person accepting the rule defaults.
DECIDED_BY = ("", "person", "defaults")
_ID = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")
_KIND_TEXT = {"empty_grasp": "empty grasp", "blocked_plan": "blocked plan"}
_FEEDBACK_CHARS = 400


@dataclass(frozen=True)
class ReviewRules:
    """The rule behind each segment's default decision.

    Attributes:
        max_turns: Longest recovery (its example turns) accepted by default; a longer one wanders.
        max_failures: Further failing turns inside a segment accepted by default.
    """

    max_turns: int = 6
    max_failures: int = 0


@dataclass
class ReviewTurn:
    """One turn of a segment as the reviewer sees it.

    Attributes:
        turn: Turn number.
        role: ``opens`` (the failure), ``example`` (would enter), or ``dropped: REASON``.
        call: The function called.
        arguments: Its arguments.
        ok: Whether the harness accepted it.
        feedback: The feedback message (cut to a few hundred characters).
        canvas: The Canvas the pilot saw, relative to the dataset folder, or ``None``.
    """

    turn: int
    role: str
    call: str
    arguments: Any
    ok: bool
    feedback: str
    canvas: str | None = None


@dataclass
class SegmentReview:
    """One recovery segment, its default and its decision.

    Attributes:
        id: Stable id (kind, opening turn and a digest of the episode and the segment's calls).
        kind: ``empty_grasp`` or ``blocked_plan``.
        episode: The episode's id in the dataset.
        run_dir: The episode folder it was exported from.
        task: Task name.
        init: Init index.
        turns: Its turns, the opening failure first.
        resolved: Whether it reached its resolution.
        default: The rule's decision (``accept`` or ``reject``).
        why: The rule's reason.
        decision: ``pending``, ``accept`` or ``reject``; only ``accept`` enters the dataset.
        decided_by: ``""`` (pending), ``person`` or ``defaults`` (a person accepted the rule defaults).
        note: The reviewer's note.
    """

    id: str
    kind: str
    episode: str
    run_dir: str
    task: str
    init: int
    turns: list[ReviewTurn]
    resolved: bool
    default: str
    why: str
    decision: str = "pending"
    decided_by: str = ""
    note: str = ""

    def examples(self) -> list[int]:
        """The turns that enter the dataset when the segment is accepted."""
        return [t.turn for t in self.turns if t.role == "example"]


def segment_id(episode: dict[str, Any], segment: Segment) -> str:
    """A segment's id: its kind and opening turn, and a digest of its episode header and calls."""
    calls = [[t.turn, (t.call or {}).get("name"), (t.call or {}).get("arguments")] for t in segment.turns]
    opened = segment.opened_by
    key = json.dumps(
        [episode, segment.kind, opened.turn, (opened.call or {}).get("name"), calls], sort_keys=True, default=str
    )
    digest = hashlib.sha256(key.encode()).hexdigest()[:10]
    return f"{segment.kind}-t{opened.turn:03d}-{digest}"


def _call_key(t: TurnRecord) -> str:
    return json.dumps([(t.call or {}).get("name"), (t.call or {}).get("arguments")], sort_keys=True, default=str)


def default_decision(segment: Segment, rules: ReviewRules = ReviewRules()) -> tuple[str, str]:
    """``(accept | reject, why)`` for a segment by :class:`ReviewRules`."""
    kind = _KIND_TEXT.get(segment.kind, segment.kind)
    n = len(segment.turns)
    if not segment.turns:
        return "reject", "none of its turns is kept by the other rules (all refused, repeated or discarded)"
    if not segment.resolved:
        end = "a holding grasp" if segment.kind == "empty_grasp" else "a feasible plan or a reached execution"
        return "reject", f"never resolved: the episode went on without {end} after the {kind}"
    if segment.failures > rules.max_failures:
        return "reject", f"{segment.failures} further failure(s) inside the recovery: it flounders before resolving"
    if n > rules.max_turns:
        return "reject", f"{n} turns long (more than {rules.max_turns}): it wanders before resolving"
    keys = [_call_key(t) for t in segment.turns]
    repeated = next((t for t, k in zip(segment.turns, keys, strict=True) if keys.count(k) > 1), None)
    if repeated is not None:
        return "reject", f"repeats {repeated.call.get('name')} with the same arguments"
    last = segment.turns[-1]
    return "accept", (
        f"resolved in {n} turn(s) after the {kind} at turn {segment.opened_by.turn} "
        f"({last.call.get('name')} at turn {last.turn}), no further failure"
    )


def review_turn(t: TurnRecord, role: str, canvas: str | None) -> ReviewTurn:
    """A turn of a segment as :class:`ReviewTurn`."""
    call, feedback = t.call or {}, t.feedback or {}
    message = str(feedback.get("message", ""))
    if len(message) > _FEEDBACK_CHARS:
        message = message[: _FEEDBACK_CHARS - 1] + "…"
    return ReviewTurn(
        t.turn, role, str(call.get("name")), call.get("arguments"), bool(feedback.get("ok")), message, canvas
    )


# ---------------------------------------------------------------------------------------------- the file


def _expect(value: Any, types: type | tuple[type, ...], where: str, what: str) -> Any:
    kinds = types if isinstance(types, tuple) else (types,)
    if not isinstance(value, kinds) or (isinstance(value, bool) and bool not in kinds):
        names = " or ".join("null" if t is type(None) else t.__name__ for t in kinds)
        raise RecordedDataError(f"{where}: {what} must be {names}, not {type(value).__name__}")
    return value


def _check_decision(d: dict[str, Any], where: str) -> None:
    if not _ID.fullmatch(_expect(d.get("id"), str, where, "id")):
        raise RecordedDataError(f"{where}: id {d['id']!r} is not a segment id")
    if d.get("decision", "pending") not in DECISIONS:
        raise RecordedDataError(f"{where}: decision must be one of {', '.join(DECISIONS)}, not {d.get('decision')!r}")
    if d.get("decided_by", "") not in DECIDED_BY:
        raise RecordedDataError(f"{where}: decided_by must be one of {DECIDED_BY}, not {d.get('decided_by')!r}")
    _expect(d.get("note", ""), str, where, "note")


def _segment_from(d: dict[str, Any], where: str) -> SegmentReview:
    _check_decision(d, where)
    for key in ("kind", "episode", "run_dir", "task", "default", "why"):
        _expect(d.get(key), str, where, key)
    _expect(d.get("init"), int, where, "init")
    _expect(d.get("resolved"), bool, where, "resolved")
    turns = []
    for i, t in enumerate(_expect(d.get("turns"), list, where, "turns")):
        w = f"{where}: turns[{i}]"
        _expect(t, dict, w, "a turn")
        for key in ("role", "call", "feedback"):
            _expect(t.get(key), str, w, key)
        _expect(t.get("turn"), int, w, "turn")
        _expect(t.get("ok"), bool, w, "ok")
        canvas = _expect(t.get("canvas"), (str, type(None)), w, "canvas")
        if canvas is not None:  # the page links it: a path inside the dataset's review folder only
            try:
                inside = check_relative(canvas, "Canvas").parts[:1] == (REVIEW_DIR,)
            except RecordedDataError as e:
                raise RecordedDataError(f"{w}: {e}") from None
            if not inside:
                raise RecordedDataError(f"{w}: canvas {canvas!r} is not an image under {REVIEW_DIR}/")
        turns.append(
            ReviewTurn(t["turn"], t["role"], t["call"], t.get("arguments"), t["ok"], t["feedback"], t["canvas"])
        )
    return SegmentReview(
        d["id"], d["kind"], d["episode"], d["run_dir"], d["task"], d["init"], turns, d["resolved"],
        d["default"], d["why"], d.get("decision", "pending"), d.get("decided_by", ""), d.get("note", ""),
    )  # fmt: skip


def read_decisions(path: str | Path) -> list[dict[str, Any]]:
    """The decisions of a review file: ``[{"id", "decision", "decided_by", "note"}]`` (a full ``review.json``
    or the file the review page saves).

    Raises:
        RecordedDataError: A file refused by the resolver, or a malformed entry (``FILE: reason``).
    """
    path = Path(path)
    folder = RecordedFolder(path.parent)
    doc = folder.read_json(path.name, "review decisions")
    where = folder.name(path.name)
    _expect(doc, dict, where, "the review document")
    if doc.get("format") != FORMAT:
        raise RecordedDataError(f"{where}: not a waa sft review file (format {doc.get('format')!r})")
    if doc.get("version") != VERSION:
        raise RecordedDataError(f"{where}: review format version {doc.get('version')!r} is not {VERSION}")
    out = []
    for i, d in enumerate(_expect(doc.get("segments"), list, where, "segments")):
        w = f"{where}: segments[{i}]"
        _expect(d, dict, w, "a segment")
        _check_decision(d, w)
        out.append(
            {
                "id": d["id"],
                "decision": d.get("decision", "pending"),
                "decided_by": d.get("decided_by", "")
                or ("person" if d.get("decision", "pending") != "pending" else ""),
                "note": d.get("note", ""),
            }
        )
    return out


def read_review(dataset: str | Path) -> tuple[list[SegmentReview], dict[str, Any]]:
    """The segments of a dataset's ``review.json`` and its header (``applied``: the ids the export included).

    Raises:
        ReviewError: The dataset has no ``review.json``.
        RecordedDataError: The file is refused or malformed (``FILE: reason``).
    """
    folder = RecordedFolder(dataset)
    if not folder.exists(REVIEW_FILE):
        raise ReviewError(f"{dataset} has no {REVIEW_FILE}: it is not a `waa sft export` dataset of this version")
    read_decisions(folder.root / REVIEW_FILE)  # header and decision fields
    doc = folder.read_json(REVIEW_FILE, "review")
    where = folder.name(REVIEW_FILE)
    segments = [_segment_from(d, f"{where}: segments[{i}]") for i, d in enumerate(doc["segments"])]
    applied = _expect(doc.get("applied", []), list, where, "applied")
    header = {
        "dataset": doc.get("dataset"),
        "runs": doc.get("runs") or [],
        "applied": [a for a in applied if isinstance(a, str)],
    }
    return segments, header


def review_document(segments: list[SegmentReview], name: str, runs: list[str], applied: list[str]) -> dict[str, Any]:
    """``review.json`` as a document."""
    return {
        "format": FORMAT,
        "version": VERSION,
        "dataset": name,
        "runs": runs,
        "applied": applied,
        "segments": [asdict(s) for s in segments],
    }


def write_review(folder: Path, doc: dict[str, Any]) -> None:
    """Write ``review.json`` and ``review/index.html`` into ``folder`` (each replaced whole, never half-written)."""
    segments = [_segment_from(d, "review") for d in doc["segments"]]
    (folder / REVIEW_DIR).mkdir(exist_ok=True)
    _replace(folder / REVIEW_FILE, json.dumps(doc, indent=1, ensure_ascii=False) + "\n")
    _replace(folder / REVIEW_DIR / "index.html", review_page(segments, str(doc.get("dataset") or folder.name)))


def _replace(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(text, encoding="utf-8")
    os.replace(tmp, path)


# ---------------------------------------------------------------------------------------------- deciding


def apply_decisions(segments: list[SegmentReview], decisions: list[dict[str, Any]], strict: bool = True) -> list[str]:
    """Set the decisions given (by id) on ``segments``; returns the ids that name no segment.

    Raises:
        ReviewError: With ``strict``, for an id that names no segment (the known ids are listed).
    """
    by_id = {s.id: s for s in segments}
    unknown = [d["id"] for d in decisions if d["id"] not in by_id]
    if unknown and strict:
        known = ", ".join(sorted(by_id)[:8]) + (" ..." if len(by_id) > 8 else "")
        raise ReviewError(f"no recovery segment {unknown[0]!r} in this dataset (its segments: {known or 'none'})")
    for d in decisions:
        s = by_id.get(d["id"])
        if s is not None and d["decision"] != "pending":
            s.decision, s.decided_by, s.note = d["decision"], d.get("decided_by") or "person", d.get("note", s.note)
    return unknown


def accept_defaults(segments: list[SegmentReview]) -> int:
    """Every pending segment takes its rule default, as decided by a person; returns how many."""
    n = 0
    for s in segments:
        if s.decision == "pending":
            s.decision, s.decided_by, n = s.default, "defaults", n + 1
    return n


# ---------------------------------------------------------------------------------------------- showing


def listing(segments: list[SegmentReview], applied: list[str] | None = None) -> str:
    """The segments as text: one block per segment, its turns, its default with the reason, its decision."""
    if not segments:
        return "no recovery segments in this dataset"
    lines = []
    for s in segments:
        state = s.decision + (f" (by {s.decided_by})" if s.decided_by else "")
        inside = "" if applied is None else ("  [in the dataset]" if s.id in applied else "  [not in the dataset]")
        lines.append(f"{s.id}  {s.kind}  {s.task} init {s.init}  ({s.episode}){inside}")
        lines.append(f"  default: {s.default} — {s.why}")
        lines.append(f"  decision: {state}" + (f" — {s.note}" if s.note else ""))
        for t in s.turns:
            args = json.dumps(t.arguments, ensure_ascii=False)
            args = args if len(args) <= 80 else args[:79] + "…"
            lines.append(
                f"    t{t.turn:<4} {t.role:<22} {t.call}({args}) -> {'ok' if t.ok else 'FAILED'}: {t.feedback[:100]}"
            )
        lines.append("")
    counts = {d: sum(s.decision == d for s in segments) for d in DECISIONS}
    lines.append(
        f"{len(segments)} segments: {counts['accept']} accepted, {counts['reject']} rejected, "
        f"{counts['pending']} pending"
    )
    return "\n".join(lines)


_PAGE_STYLE = """
body{font-family:system-ui,sans-serif;margin:1.5em;background:#fafafa;color:#222}
section{background:#fff;border:1px solid #ddd;border-radius:6px;margin:1em 0;padding:.8em 1em}
h2{font-size:1.05em;margin:.2em 0} .why{color:#555} .turns{display:flex;gap:.8em;overflow-x:auto;padding:.5em 0}
figure{margin:0;min-width:320px;max-width:420px} figure img{width:100%;border:1px solid #ccc}
figcaption{font-size:.85em} .opens{color:#b00} .dropped{color:#888} .example{color:#070}
code{background:#f3f3f3;padding:0 .2em;word-break:break-all} label{margin-right:1em}
"""

_PAGE_SCRIPT = """
const data = JSON.parse(document.getElementById('segments').textContent);
function decisions() {
  return {format: 'waa-sft-review', version: 1, segments: data.map(s => {
    const d = document.querySelector('input[name="d-' + s.id + '"]:checked').value;
    return {id: s.id, decision: d, decided_by: d === 'pending' ? '' : 'person',
            note: document.getElementById('n-' + s.id).value};
  })};
}
function save() {
  const blob = new Blob([JSON.stringify(decisions(), null, 1)], {type: 'application/json'});
  const a = document.createElement('a');
  a.href = URL.createObjectURL(blob); a.download = 'decisions.json'; a.click();
}
"""


def review_page(segments: list[SegmentReview], title: str) -> str:
    """``review/index.html``: each segment with the Canvas of every turn, its default and decision controls.

    The page saves the decisions as a JSON file, read back by ``waa sft review DATASET --decisions FILE``.
    """
    esc = html.escape
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'>",
        f"<title>Recovery review: {esc(title)}</title><style>{_PAGE_STYLE}</style></head><body>",
        f"<h1>Recovery segments of {esc(title)}</h1>",
        "<p>Each segment starts at a failure (red); the green turns are the examples it adds when accepted. "
        "Decide each one, save the decisions, then run <code>waa sft review DATASET --decisions FILE</code> and "
        "re-export with <code>--review DATASET/review.json</code>.</p>",
        "<p><button onclick='save()'>Save decisions (decisions.json)</button></p>",
    ]
    if not segments:
        parts.append("<p>No recovery segments.</p>")
    for s in segments:
        parts.append(f"<section id='{esc(s.id)}'><h2>{esc(s.id)} — {esc(_KIND_TEXT.get(s.kind, s.kind))}, ")
        parts.append(f"{esc(s.task)} init {s.init} <small>({esc(s.episode)})</small></h2>")
        parts.append(f"<p class='why'>Default: <b>{esc(s.default)}</b> — {esc(s.why)}</p><div class='turns'>")
        for t in s.turns:
            cls = t.role.split(":")[0]
            img = (
                f"<img src='{esc(t.canvas.removeprefix(REVIEW_DIR + '/'))}' alt='Canvas of turn {t.turn}'>"
                if t.canvas
                else ""
            )
            args = json.dumps(t.arguments, ensure_ascii=False)
            parts.append(
                f"<figure>{img}<figcaption><b>turn {t.turn}</b> <span class='{esc(cls)}'>{esc(t.role)}</span><br>"
                f"<code>{esc(t.call)}({esc(args)})</code><br>{'ok' if t.ok else '<b>failed</b>'}: {esc(t.feedback)}"
                "</figcaption></figure>"
            )
        parts.append("</div><p>")
        for d in DECISIONS:
            checked = " checked" if s.decision == d else ""
            parts.append(f"<label><input type='radio' name='d-{esc(s.id)}' value='{d}'{checked}> {d}</label>")
        parts.append(
            f"<input id='n-{esc(s.id)}' placeholder='note' size='50' value='{esc(s.note)}'>"
            f" <small>now: {esc(s.decision)}{' by ' + esc(s.decided_by) if s.decided_by else ''}</small></p></section>"
        )
    data = json.dumps([{"id": s.id} for s in segments]).replace("</", "<\\/")
    parts.append(f"<script type='application/json' id='segments'>{data}</script><script>{_PAGE_SCRIPT}</script>")
    parts.append("</body></html>\n")
    return "".join(parts)


@dataclass
class ReviewSummary:
    """What ``waa sft review`` did.

    Attributes:
        segments: Every segment after the changes.
        changed: Ids whose decision changed in this call.
        applied: Ids the dataset's export included.
        runs: The run folders the dataset was exported from.
    """

    segments: list[SegmentReview]
    changed: list[str] = field(default_factory=list)
    applied: list[str] = field(default_factory=list)
    runs: list[str] = field(default_factory=list)

    def stale(self) -> list[str]:
        """Ids whose current decision differs from what the dataset holds (a re-export applies them)."""
        return [s.id for s in self.segments if (s.decision == "accept") != (s.id in self.applied)]


def review_dataset(
    dataset: str | Path,
    accept: list[str] | None = None,
    reject: list[str] | None = None,
    defaults: bool = False,
    decisions: str | None = None,
) -> ReviewSummary:
    """``waa sft review``: read a dataset's review, apply the decisions given, write it back.

    Order: the decisions file, then ``defaults`` (pending segments take their rule default), then the
    ids given one by one (``accept`` / ``reject``), so a person's explicit word comes last.

    Raises:
        ReviewError: No ``review.json``, an unknown id, or one id both accepted and rejected.
        RecordedDataError: A refused or malformed review or decisions file.
    """
    accept, reject = list(accept or []), list(reject or [])
    both = sorted(set(accept) & set(reject))
    if both:
        raise ReviewError(f"segment {both[0]!r} is both accepted and rejected")
    given = read_decisions(decisions) if decisions is not None else None  # a refused file is named first
    segments, header = read_review(dataset)
    before = {s.id: (s.decision, s.decided_by, s.note) for s in segments}
    if given is not None:
        apply_decisions(segments, given)
    if defaults:
        accept_defaults(segments)
    apply_decisions(segments, [{"id": i, "decision": "accept", "decided_by": "person"} for i in accept])
    apply_decisions(segments, [{"id": i, "decision": "reject", "decided_by": "person"} for i in reject])
    changed = [s.id for s in segments if before[s.id] != (s.decision, s.decided_by, s.note)]
    folder = Path(dataset)
    if changed:
        write_review(
            folder, review_document(segments, header["dataset"] or folder.name, header["runs"], header["applied"])
        )
    return ReviewSummary(segments, changed, header["applied"], header["runs"])
