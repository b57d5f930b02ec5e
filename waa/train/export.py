"""``waa sft export``: successful episodes -> a LLaMA-Factory ShareGPT dataset, a ``datasets`` copy, a card.

One example per kept turn (:mod:`waa.train.selection`) from the exact recorded request
(:mod:`waa.train.request`) and the executed call as ``<tool_call>{json}</tool_call>``, the
format :mod:`waa.models.tool_calls` parses. Inits inside ``in_domain`` form the ``train`` split,
the others ``ood`` (paper sec. 4: in-domain episodes share the training seed range).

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

from waa.traces.recorded import RecordedFolder, decode_image
from waa.train.card import card_markdown, card_stats
from waa.train.episodes import find_episodes, open_episode, read_header
from waa.train.errors import ExportError, TrainError
from waa.train.request import Request, turn_request
from waa.train.selection import select_turns

__all__ = ["ExportConfig", "ExportSummary", "export", "find_episodes", "parse_ranges", "target_text"]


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
        recovery: Keep recovery segments (marked, and listed in ``recovery.jsonl`` for review).
        keep_reasoning: Keep the teacher's OBSERVED / INTENT text before the call in the target.
        processor: A model folder whose processor counts tokens per example for the card.
        overwrite: Replace an existing dataset folder.
        name: Dataset name (file prefix and ``dataset_info.json`` key).
    """

    runs: list[str]
    out: str
    in_domain: str = "0-24"
    recovery: bool = False
    keep_reasoning: bool = False
    processor: str | None = None
    overwrite: bool = False
    name: str = "waa_pilot"
    ranges: list[tuple[int, int]] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not self.runs:
            raise ExportError("give at least one run folder")
        self.ranges = parse_ranges(self.in_domain)

    def split_of(self, init: int) -> str:
        return "train" if any(a <= init <= b for a, b in self.ranges) else "ood"


def target_text(call: dict[str, Any], reasoning: str | None = None) -> str:
    """The assistant text of an example: ``<tool_call>`` block, optionally after the teacher's text."""
    block = (
        "<tool_call>\n"
        + json.dumps({"name": call["name"], "arguments": call.get("arguments") or {}})
        + "\n</tool_call>"
    )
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


def _sharegpt(row: dict[str, Any], request_messages: list[dict[str, Any]], keep_reasoning: bool) -> dict[str, Any]:
    system = next((m["content"] for m in request_messages if m["role"] == "system"), "")
    user = next(m["content"] for m in request_messages if m["role"] == "user")
    text = user if isinstance(user, str) else "".join(p["text"] if p["type"] == "text" else "<image>" for p in user)
    if keep_reasoning:
        answer = {"role": "assistant", "content": row["target"]}
    else:
        answer = {"role": "function_call", "content": json.dumps(row["call"])}
    return {
        "messages": [{"role": "user", "content": text}, answer],
        "system": system,
        "tools": row["tools"],
        "images": row["images"],
    }


def _dataset_info(name: str, splits: list[str]) -> dict[str, Any]:
    tags = {
        "role_tag": "role",
        "content_tag": "content",
        "user_tag": "user",
        "assistant_tag": "assistant",
        "function_tag": "function_call",
        "observation_tag": "observation",
        "system_tag": "system",
    }
    columns = {"messages": "messages", "system": "system", "tools": "tools", "images": "images"}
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


def export(config: ExportConfig) -> ExportSummary:
    """Build the dataset (see the module docstring); nothing is written before every trace has been read.

    Raises:
        ExportError: Nothing to export, a bad setting, an ``out`` folder that may not be replaced, or a
            failed write (``out`` is then left as it was).
        RecordedDataError: A trace file refused by the resolver (``FILE: reason``).
    """
    _check_out(config)
    episodes = find_episodes(config.runs)
    rows, sources, requests, recovery = [], [], [], []
    for index, folder in enumerate(episodes):
        recorded = RecordedFolder(folder)
        ep = read_header(recorded)
        eid = _episode_id(ep, index)
        outcome = ep.get("outcome") or {}
        src = {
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
        sources.append(src)
        status = ep.get("status", "unknown")
        if status != "finished" or outcome.get("success") is not True:
            src["reason"] = "not a successful finished episode" if status == "finished" else status
            continue
        trace = open_episode(recorded)
        kept, src["dropped"] = select_turns(trace.turns, config.recovery)
        src["used"], src["kept"] = bool(kept), len(kept)
        if not kept:
            src["reason"] = "no turn kept"
        taken: dict[str, str] = {}
        for sel in kept:
            t = sel.turn
            request = turn_request(trace, t, recorded)
            row = {
                "id": f"{eid}_t{t.turn:04d}",
                "messages": json.dumps(request.messages),
                "tools": json.dumps(request.tools),
                "images": _image_names(eid, request, taken),
                "target": target_text(t.call, t.pilot_output if config.keep_reasoning else None),
                "call": {"name": t.call["name"], "arguments": t.call.get("arguments") or {}},
                "tool": t.call["name"],
                "split": src["split"],
                "task": src["task"],
                "init": src["init"],
                "turn": t.turn,
                "episode": eid,
                "pilot": src["pilot"],
                "privileged": src["privileged"],
                "recovery": sel.recovery or "",
                "input_source": request.source,
                "rendered": request.rendered,
                "user_chars": len(request.user_text()),
            }
            rows.append(row)
            requests.append(request)
            if sel.recovery:
                recovery.append({"id": row["id"], "segment": sel.recovery, "run_dir": str(folder), "turn": t.turn})
    if not rows:
        raise ExportError(f"no example kept from {len(episodes)} episodes (none successful, or every turn dropped)")
    _count_tokens(config, rows, requests)
    out = _check_out(config)  # again: the folder may have changed while the traces were read
    out.parent.mkdir(parents=True, exist_ok=True)
    stage = _fresh_folder(out, "partial")
    try:
        _write(stage, config, rows, requests, sources, recovery)
        _publish(stage, out)
    except OSError as e:
        shutil.rmtree(stage, ignore_errors=True)
        raise ExportError(f"{out}: writing the dataset failed ({e}); {out} was left as it was") from None
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    splits = {s: sum(1 for r in rows if r["split"] == s) for s in ("train", "ood")}
    used = sum(1 for s in sources if s["used"])
    return ExportSummary(str(out), splits, used, len(sources) - used, len(recovery))


def _count_tokens(config: ExportConfig, rows: list[dict[str, Any]], requests: list[Request]) -> None:
    if not config.processor:
        return
    from transformers import AutoProcessor

    from waa.train.encode import encode_row, ensure_tool_template

    # bandit B615 kept: a local folder only, local_files_only=True (no hub here, nothing is downloaded)
    processor = AutoProcessor.from_pretrained(config.processor, local_files_only=True)  # nosec B615
    ensure_tool_template(processor)
    for row, req in zip(rows, requests, strict=True):
        images = [decode_image(img.data, f"{row['id']}: {img.name}") for img in req.images]
        try:
            row["tokens"] = len(encode_row(processor, {**row, "images": images})["input_ids"])
        except TrainError:
            raise
        except Exception as e:  # the processor is third-party code fed with recorded text: name the example
            raise ExportError(f"example {row['id']}: cannot be encoded: {type(e).__name__}: {e}") from None


def _write(out: Path, config: ExportConfig, rows, requests: list[Request], sources, recovery) -> None:
    """The dataset files in ``out`` (a fresh folder): images as read and checked, never copied by path."""
    from waa.train.hf import save_hf

    (out / "images").mkdir(exist_ok=True)
    for row, req in zip(rows, requests, strict=True):
        for img, rel in zip(req.images, row["images"], strict=True):
            (out / rel).parent.mkdir(parents=True, exist_ok=True)
            (out / rel).write_bytes(img.data)
    splits = ["train", "ood"]
    for split in splits:
        data = [_sharegpt(r, json.loads(r["messages"]), config.keep_reasoning) for r in rows if r["split"] == split]
        (out / f"{config.name}_{split}.json").write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    (out / "dataset_info.json").write_text(json.dumps(_dataset_info(config.name, splits), indent=2) + "\n")
    save_hf(out, rows, splits)
    if recovery:
        (out / "recovery.jsonl").write_text("".join(json.dumps(r) + "\n" for r in recovery), encoding="utf-8")
    settings = {k: v for k, v in asdict(config).items() if k not in ("ranges", "overwrite")}
    stats = card_stats(rows, sources, settings)
    (out / "card.json").write_text(json.dumps(stats, indent=2) + "\n", encoding="utf-8")
    (out / "README.md").write_text(card_markdown(config.name, stats), encoding="utf-8")
