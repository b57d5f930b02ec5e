"""``waa sft export``: successful episodes -> a LLaMA-Factory ShareGPT dataset, a ``datasets`` copy, a card.

One example per kept turn (:mod:`waa.train.selection`): the recorded request of the turn as a sample
input (:mod:`waa.train.sample`: the turn's own system and user message, earlier turns' model text
removed, the answer format asking for what the target holds) and the executed call as
``<tool_call>{json}</tool_call>``, the format :mod:`waa.models.tool_calls` parses. Inits inside
``in_domain`` form the ``train`` split, the others ``ood`` (paper sec. 4: in-domain episodes share the
training seed range); an empty split is neither written nor registered.

Train/serve parity: each ShareGPT example's ``system`` is the system text followed by waa's tools block
(:func:`waa.train.chat_template.tools_block`), with no ``tools`` column, and its answer is the target
text as an ``assistant`` message; so LLaMA-Factory's Qwen templates render exactly the text waa's chat
template renders for the same messages and tools, which ``waa train`` trains on and serves with.

Recovery segments enter only once reviewed (:mod:`waa.train.review`): every segment found is written
to ``review.json`` and ``review/index.html`` with its rule-based default, and only those accepted in
the decisions given with ``review`` become examples.

The traces are recorded data from anywhere: they are found and read through the resolver
(:mod:`waa.train.episodes`, :mod:`waa.train.request`), every trace is read and every image checked
before anything is written, and the dataset is written into a fresh staging folder beside
``out`` (``.<name>.partial-*``) that replaces it only once complete, so a refused or failed export
leaves ``out`` as it was (a killed one leaves at most that hidden staging folder).
"""

from __future__ import annotations

import json
import os
import re
import secrets
import shutil
from dataclasses import asdict, dataclass, field
from pathlib import Path, PurePosixPath
from typing import Any

from waa.traces.errors import RecordedDataError
from waa.traces.recorded import RecordedFolder, decode_image
from waa.train.card import card_markdown, card_stats
from waa.train.chat_template import tools_block
from waa.train.episodes import find_episodes, open_episode, read_header
from waa.train.errors import ExportError, TrainError
from waa.train.request import Request, turn_request
from waa.train.review import (
    REVIEW_DIR,
    REVIEW_FILE,
    ReviewRules,
    SegmentReview,
    apply_decisions,
    default_decision,
    read_decisions,
    review_document,
    review_turn,
    segment_id,
    write_review,
)
from waa.train.sample import Leak, SampleInput, sample_input
from waa.train.selection import Selected, Selection, select_turns

__all__ = ["ExportConfig", "ExportSummary", "export", "find_episodes", "parse_ranges", "target_text"]

#: ``review`` value that discards an earlier review of ``out`` on purpose.
NO_REVIEW = "none"


def parse_ranges(text: str) -> list[tuple[int, int]]:
    """``"0-24,40"`` -> ``[(0, 24), (40, 40)]`` (inclusive)."""
    out = []
    for piece in text.split(","):
        piece = piece.strip()
        try:
            lo, _, hi = piece.partition("-")
            a, b = int(lo), int(hi or lo)
        except ValueError:
            raise ExportError(f"bad init range {piece!r}: write e.g. 0-24 or 0-24,40-44") from None
        if a < 0 or b < a:
            raise ExportError(f"bad init range {piece!r}: need 0 <= start <= end")
        out.append((a, b))
    return out


@dataclass
class ExportConfig:
    """What ``waa sft export`` does.

    Attributes:
        runs: Episode folders, or folders holding them (a ``waa eval`` output), searched recursively.
        out: Dataset folder (must be new or empty unless ``overwrite``).
        in_domain: Init ranges of the ``train`` split; other inits go to ``ood``.
        review: A review file (a dataset's ``review.json``, or the review page's saved decisions): its
            accepted recovery segments enter. ``None``: none enter (all are listed for review);
            ``"none"``: the same, also when ``out`` holds a review with decisions (which is otherwise refused).
        keep_reasoning: Keep the teacher's OBSERVED / INTENT text before the call in the target (the
            prompt then keeps asking for it); by default targets are the call alone and the prompt says so.
        processor: A model folder whose processor counts tokens per example for the card.
        overwrite: Replace an existing dataset folder.
        name: Dataset name (file prefix and ``dataset_info.json`` key).
        rules: The rule behind each recovery segment's default decision.
    """

    runs: list[str]
    out: str
    in_domain: str = "0-24"
    review: str | None = None
    keep_reasoning: bool = False
    processor: str | None = None
    overwrite: bool = False
    name: str = "waa_pilot"
    rules: ReviewRules = field(default_factory=ReviewRules)
    ranges: list[tuple[int, int]] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not self.runs:
            raise ExportError("give at least one run folder")
        self.ranges = parse_ranges(self.in_domain)

    def split_of(self, init: int) -> str:
        return "train" if any(a <= init <= b for a, b in self.ranges) else "ood"


def target_text(call: dict[str, Any], reasoning: str | None = None) -> str:
    """The assistant text of an example: ``<tool_call>`` block, optionally after the teacher's text.

    The JSON is written as LLaMA-Factory's Qwen function formatter and the chat template's ``tojson``
    write it (``ensure_ascii=False``), so the three agree on every character.
    """
    body = {"name": call["name"], "arguments": call.get("arguments") or {}}
    block = "<tool_call>\n" + json.dumps(body, ensure_ascii=False) + "\n</tool_call>"
    return f"{reasoning.strip()}\n{block}" if reasoning and reasoning.strip() else block


def _episode_id(ep: dict[str, Any], index: int) -> str:
    """A file-name-safe id (it names the episode's image folder in the dataset): no separators, no ``..``."""
    task = re.sub(r"[^A-Za-z0-9_.-]+", "_", str(ep.get("task", "task"))).replace("..", "_")
    return f"{index:04d}_{task}_init{int(ep.get('init_index', 0))}"


def _image_names(eid: str, request: Request, taken: dict[str, str]) -> list[str]:
    """Dataset paths of a request's images: ``images/<episode>/<file name>``, one per distinct trace file."""
    names = []
    for img in request.images:
        base = PurePosixPath(img.name).name
        name = f"images/{eid}/{base}"
        k = 1
        while taken.get(name, img.name) != img.name:  # two trace files with one name: keep both
            name, k = f"images/{eid}/{k}_{base}", k + 1
        taken[name] = img.name
        names.append(name)
    return names


def _flat(content: Any) -> str:
    """A message's content as one string, ``<image>`` for each image part (LLaMA-Factory's placeholder);
    the parts are joined with nothing between them, as the chat template renders them."""
    if isinstance(content, str):
        return content
    return "".join(p["text"] if p["type"] == "text" else "<image>" for p in content)


def sharegpt_example(row: dict[str, Any]) -> dict[str, Any]:
    """A row as a LLaMA-Factory ShareGPT example: the system text with the tools block, the user turn, the target.

    No ``tools`` column: LLaMA-Factory would render a tools block of its own. The answer is an
    ``assistant`` message holding the target text, so no function formatter rewrites the call
    (the ``qwen3_5`` template's would turn the JSON into XML).
    """
    messages = json.loads(row["messages"])
    system = next((_flat(m["content"]) for m in messages if m["role"] == "system"), "")
    user = next(m["content"] for m in messages if m["role"] == "user")
    return {
        "messages": [{"role": "user", "content": _flat(user)}, {"role": "assistant", "content": row["target"]}],
        "system": system + tools_block(json.loads(row["tools"]) if row["tools"] else []),
        "images": row["images"],
    }


def _dataset_info(name: str, splits: list[str]) -> dict[str, Any]:
    """``dataset_info.json``: one entry per split given (only non-empty ones: LLaMA-Factory fails on an empty file)."""
    tags = {
        "role_tag": "role",
        "content_tag": "content",
        "user_tag": "user",
        "assistant_tag": "assistant",
        "system_tag": "system",
    }
    columns = {"messages": "messages", "system": "system", "images": "images"}
    return {
        f"{name}_{s}": {"file_name": f"{name}_{s}.json", "formatting": "sharegpt", "columns": columns, "tags": tags}
        for s in splits
    }


@dataclass
class ExportSummary:
    """Counts of an export (the card has the rest)."""

    out: str
    examples: dict[str, int]
    episodes_used: int
    episodes_skipped: int
    recovery_examples: int
    segments: int = 0
    segments_accepted: int = 0
    segments_pending: int = 0


def _decided_review(out: Path) -> int:
    """How many segments of ``out``'s ``review.json`` carry a decision (0 when there is none or it is unreadable)."""
    try:
        return sum(d["decision"] != "pending" for d in read_decisions(out / REVIEW_FILE))
    except (OSError, RecordedDataError):  # an unreadable review holds no decision to protect
        return 0


def _check_out(config: ExportConfig) -> Path:
    """``out``, refused when it is not a folder, holds files (without ``overwrite``) or would replace an input."""
    out = Path(config.out)
    if out.is_symlink() or out.exists():
        if not out.is_dir():
            raise ExportError(f"{out}: not a folder; give a new or empty folder as --out")
        if any(out.iterdir()) and not config.overwrite:
            raise ExportError(f"{out} is not empty; pass --overwrite to replace it")
        real = out.resolve()
        for run in config.runs:
            r = Path(run).resolve()
            if real == r or real in r.parents:
                raise ExportError(f"{out}: the dataset folder holds the traces it is exported from ({run})")
        decided = _decided_review(out) if (out / REVIEW_FILE).is_file() and config.review is None else 0
        if decided:
            raise ExportError(
                f"{out}/{REVIEW_FILE} holds {decided} review decision(s) that replacing {out} would lose: pass "
                f"--review {out}/{REVIEW_FILE} to apply them, or --review {NO_REVIEW} to discard them"
            )
    return out


def _fresh_folder(out: Path, kind: str) -> Path:
    """A new folder beside ``out`` (hidden; made with the usual permissions, unlike ``mkdtemp``'s 0700)."""
    path = out.parent / f".{out.name}.{kind}-{os.getpid()}-{secrets.token_hex(4)}"
    path.mkdir()
    return path


def _publish(stage: Path, out: Path) -> None:
    """Put the finished ``stage`` folder in place of ``out`` (renames: the old dataset goes only at the end)."""
    old = None
    if out.is_symlink() or out.exists():
        if out.is_dir() and not out.is_symlink() and not any(out.iterdir()):
            out.rmdir()
        else:
            old = _fresh_folder(out, "old")
            os.replace(out, old / out.name)
    try:
        os.replace(stage, out)
    except OSError:
        if old is not None:  # put the old dataset back before reporting the failure
            os.replace(old / out.name, out)
            old.rmdir()
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)


@dataclass
class _Found:
    """What the export gathered before writing anything."""

    rows: list[dict[str, Any]] = field(default_factory=list)
    requests: list[Request] = field(default_factory=list)
    sources: list[dict[str, Any]] = field(default_factory=list)
    reviews: list[SegmentReview] = field(default_factory=list)
    #: Review images: dataset-relative path -> bytes (Canvases of every turn of every segment).
    review_images: dict[str, bytes] = field(default_factory=dict)
    inputs: dict[str, int] = field(default_factory=lambda: {"previous_intent_lines": 0, "history_messages": 0})
    reworded: int = 0


def _decisions(config: ExportConfig) -> dict[str, dict[str, Any]]:
    """The review decisions to apply, by segment id (``{}`` without a review file)."""
    if config.review is None or config.review == NO_REVIEW:
        return {}
    return {d["id"]: d for d in read_decisions(config.review)}


def _segment_reviews(
    selection: Selection,
    ep: dict[str, Any],
    src: dict[str, Any],
    recorded: RecordedFolder,
    turns: dict[int, Any],
    config: ExportConfig,
    found: _Found,
) -> dict[int, SegmentReview]:
    """A :class:`SegmentReview` per segment of one episode (default decision, the Canvas of every turn)."""
    out = {}
    for seg in selection.segments:
        sid = segment_id(ep, seg)
        members = {t.turn for t in seg.turns}
        rows = []
        for n in seg.span:
            t = turns[n]
            role = (
                "opens"
                if n == seg.opened_by.turn
                else "example"
                if n in members
                else f"dropped: {selection.reasons.get(n)}"
            )
            canvas = None
            if t.canvas is not None:
                canvas = f"{REVIEW_DIR}/{sid}/t{n:04d}{PurePosixPath(t.canvas).suffix or '.png'}"
                found.review_images[canvas] = recorded.image_bytes(t.canvas, "Canvas")
            rows.append(review_turn(t, role, canvas))
        default, why = default_decision(seg, config.rules)
        out[seg.index] = SegmentReview(
            sid,
            seg.kind,
            src["episode"],
            src["run_dir"],
            str(src["task"]),
            src["init"],
            rows,
            seg.resolved,
            default,
            why,
        )
    return out


def _episode_rows(folder: Path, index: int, config: ExportConfig, decisions: dict[str, Any], found: _Found) -> None:
    """Read one episode and add its examples, its source entry and its segments to ``found``."""
    recorded = RecordedFolder(folder)
    ep = read_header(recorded)
    eid = _episode_id(ep, index)
    outcome = ep.get("outcome") or {}
    src: dict[str, Any] = {
        "episode": eid,
        "run_dir": str(folder),
        "task": ep.get("task"),
        "init": int(ep.get("init_index", 0)),
        "pilot": (ep.get("pilot") or {}).get("name", "?"),
        "privileged": bool(ep.get("privileged")) or any(b.get("privileged") for b in ep.get("backends") or []),
        "split": config.split_of(int(ep.get("init_index", 0))),
        "used": False,
        "kept": 0,
    }
    found.sources.append(src)
    status = ep.get("status", "unknown")
    if status != "finished" or outcome.get("success") is not True:
        src["reason"] = "not a successful finished episode" if status == "finished" else status
        return
    trace = open_episode(recorded)
    turns = {t.turn: t for t in trace.turns}
    # Decisions are looked up by segment id, which needs the segment described: selection asks per segment.
    selection = select_turns(
        trace.turns, lambda seg: decisions.get(segment_id(ep, seg), {}).get("decision") == "accept"
    )
    reviews = _segment_reviews(selection, ep, src, recorded, turns, config, found)
    apply_decisions(list(reviews.values()), list(decisions.values()), strict=False)
    found.reviews += reviews.values()
    src["dropped"] = dict(selection.dropped)
    taken: dict[str, str] = {}
    earlier: list[str] = []
    instruction = str(ep.get("instruction") or "")
    by_turn = {sel.turn.turn: sel for sel in selection.kept}
    for t in trace.turns:
        sel = by_turn.get(t.turn)
        if sel is not None:
            row_id = f"{eid}_t{t.turn:04d}"
            request = turn_request(trace, t, recorded)
            try:
                sample = sample_input(
                    request.messages, earlier, config.keep_reasoning, f"example {row_id}", instruction
                )
            except Leak:
                src["dropped"]["teacher_text_in_input"] = src["dropped"].get("teacher_text_in_input", 0) + 1
                sel = None
            if sel is not None:
                _add_row(found, src, sel, request, sample, row_id, taken, config)
                src["kept"] += 1
        earlier.append(t.pilot_output or "")
    src["used"] = bool(src["kept"])
    if not src["used"]:
        src["reason"] = "no turn kept"


def _add_row(
    found: _Found,
    src: dict[str, Any],
    sel: Selected,
    request: Request,
    sample: SampleInput,
    row_id: str,
    taken: dict[str, str],
    config: ExportConfig,
) -> None:
    """Add the example of one kept turn: its sample input, the recorded images and tools, the target."""
    t = sel.turn
    if not request.tools and not any(m["role"] == "system" and m["content"] for m in sample.messages):
        raise ExportError(f"example {row_id}: the request has neither a system prompt nor tools")
    request = Request(sample.messages, request.images, request.tools, request.source, request.rendered)
    found.inputs["previous_intent_lines"] += len(sample.removed_lines)
    found.inputs["history_messages"] += sample.dropped_messages
    found.reworded += int(sample.reworded)
    row = {
        "id": row_id,
        "messages": json.dumps(sample.messages, ensure_ascii=False),
        "tools": json.dumps(request.tools, ensure_ascii=False),
        "images": _image_names(src["episode"], request, taken),
        "target": target_text(t.call, t.pilot_output if config.keep_reasoning else None),
        "call": {"name": t.call["name"], "arguments": t.call.get("arguments") or {}},
        "tool": t.call["name"],
        "split": src["split"],
        "task": src["task"],
        "init": src["init"],
        "turn": t.turn,
        "episode": src["episode"],
        "pilot": src["pilot"],
        "privileged": src["privileged"],
        "recovery": sel.recovery or "",
        "input_source": request.source,
        "rendered": request.rendered,
        "user_chars": len(request.user_text()),
    }
    found.rows.append(row)
    found.requests.append(request)


def export(config: ExportConfig) -> ExportSummary:
    """Build the dataset (see the module docstring); nothing is written before every trace has been read.

    Raises:
        ExportError: Nothing to export, a bad setting, an ``out`` folder that may not be replaced (or whose
            review decisions it would lose), a prompt asking for an answer format the targets do not
            follow, or a failed write (``out`` is then left as it was).
        RecordedDataError: A trace or review file refused by the resolver (``FILE: reason``).
    """
    _check_out(config)
    decisions = _decisions(config)
    episodes = find_episodes(config.runs)
    found = _Found()
    for index, folder in enumerate(episodes):
        _episode_rows(folder, index, config, decisions, found)
    if not found.rows:
        raise ExportError(f"no example kept from {len(episodes)} episodes (none successful, or every turn dropped)")
    _count_tokens(config, found.rows, found.requests)
    out = _check_out(config)  # again: the folder may have changed while the traces were read
    out.parent.mkdir(parents=True, exist_ok=True)
    stage = _fresh_folder(out, "partial")
    try:
        _write(stage, config, found, decisions)
        _publish(stage, out)
    except OSError as e:
        shutil.rmtree(stage, ignore_errors=True)
        raise ExportError(f"{out}: writing the dataset failed ({e}); {out} was left as it was") from None
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    splits = {s: sum(1 for r in found.rows if r["split"] == s) for s in ("train", "ood")}
    used = sum(1 for s in found.sources if s["used"])
    return ExportSummary(
        str(out),
        splits,
        used,
        len(found.sources) - used,
        sum(1 for r in found.rows if r["recovery"]),
        len(found.reviews),
        sum(r.decision == "accept" for r in found.reviews),
        sum(r.decision == "pending" for r in found.reviews),
    )


def _count_tokens(config: ExportConfig, rows: list[dict[str, Any]], requests: list[Request]) -> None:
    if not config.processor:
        return
    from transformers import AutoProcessor

    from waa.train.encode import encode_row, install_template, model_type_of

    # bandit B615 kept: a local folder only, local_files_only=True (no hub here, nothing is downloaded)
    processor = AutoProcessor.from_pretrained(config.processor, local_files_only=True)  # nosec B615
    install_template(processor, model_type_of(config.processor))
    for row, req in zip(rows, requests, strict=True):
        images = [decode_image(img.data, f"{row['id']}: {img.name}") for img in req.images]
        try:
            row["tokens"] = len(encode_row(processor, {**row, "images": images})["input_ids"])
        except TrainError:
            raise
        except Exception as e:  # the processor is third-party code fed with recorded text: name the example
            raise ExportError(f"example {row['id']}: cannot be encoded: {type(e).__name__}: {e}") from None


def _write(out: Path, config: ExportConfig, found: _Found, decisions: dict[str, Any]) -> None:
    """The dataset files in ``out`` (a fresh folder): images as read and checked, never copied by path."""
    from waa.train.hf import save_hf

    rows = found.rows
    (out / "images").mkdir(exist_ok=True)
    for row, req in zip(rows, found.requests, strict=True):
        for img, rel in zip(req.images, row["images"], strict=True):
            (out / rel).parent.mkdir(parents=True, exist_ok=True)
            (out / rel).write_bytes(img.data)
    splits = [s for s in ("train", "ood") if any(r["split"] == s for r in rows)]
    for split in splits:
        data = [sharegpt_example(r) for r in rows if r["split"] == split]
        text = json.dumps(data, indent=1, ensure_ascii=False) + "\n"
        (out / f"{config.name}_{split}.json").write_text(text, encoding="utf-8")
    (out / "dataset_info.json").write_text(json.dumps(_dataset_info(config.name, splits), indent=2) + "\n")
    save_hf(out, rows, splits)
    for rel, data in found.review_images.items():
        (out / rel).parent.mkdir(parents=True, exist_ok=True)
        (out / rel).write_bytes(data)
    applied = sorted({r.id for r in found.reviews if r.decision == "accept"})
    write_review(out, review_document(found.reviews, config.name, [str(r) for r in config.runs], applied))
    settings = {k: v for k, v in asdict(config).items() if k not in ("ranges", "overwrite")}
    unknown = sorted(set(decisions) - {r.id for r in found.reviews})
    review = {"segments": [asdict(r) for r in found.reviews], "applied": applied, "unknown_decisions": unknown}
    inputs = {**found.inputs, "reworded_examples": found.reworded}
    stats = card_stats(rows, found.sources, settings, review, inputs)
    (out / "card.json").write_text(json.dumps(stats, indent=2, ensure_ascii=False) + "\n", encoding="utf-8")
    (out / "README.md").write_text(card_markdown(config.name, stats), encoding="utf-8")
