"""``waa sft export``: successful episodes -> a LLaMA-Factory ShareGPT dataset, a ``datasets`` copy, a card.

One example per kept turn (:mod:`waa.train.selection`) from the exact recorded request
(:mod:`waa.train.request`) and the executed call as ``<tool_call>{json}</tool_call>``, the
format :mod:`waa.models.tool_calls` parses. Inits inside ``in_domain`` form the ``train`` split,
the others ``ood`` (paper sec. 4: in-domain episodes share the training seed range).
"""

from __future__ import annotations

import json
import shutil
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from waa.traces.reader import EpisodeTrace
from waa.traces.records import EPISODE_FILE
from waa.train.card import card_markdown, card_stats
from waa.train.errors import ExportError
from waa.train.request import turn_request
from waa.train.selection import select_turns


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


def find_episodes(paths: list[str]) -> list[Path]:
    """Every episode folder under ``paths`` (a folder with ``episode.json``), sorted, without duplicates."""
    found: set[Path] = set()
    for p in map(Path, paths):
        if not p.exists():
            raise ExportError(f"{p} does not exist")
        if (p / EPISODE_FILE).is_file():
            found.add(p.resolve())
        found |= {e.parent.resolve() for e in p.rglob(EPISODE_FILE)}
    if not found:
        raise ExportError(f"no episode folders (with {EPISODE_FILE}) under {', '.join(paths)}")
    return sorted(found)


def target_text(call: dict[str, Any], reasoning: str | None = None) -> str:
    """The assistant text of an example: ``<tool_call>`` block, optionally after the teacher's text."""
    block = "<tool_call>\n" + json.dumps({"name": call["name"], "arguments": call["arguments"]}) + "\n</tool_call>"
    return f"{reasoning.strip()}\n{block}" if reasoning and reasoning.strip() else block


def _episode_id(trace: EpisodeTrace, index: int) -> str:
    ep = trace.episode
    return f"{index:04d}_{str(ep.get('task', 'task')).replace('/', '_')}_init{ep.get('init_index', 0)}"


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


def _prepare_out(config: ExportConfig) -> Path:
    out = Path(config.out)
    if out.exists() and any(out.iterdir()):
        if not config.overwrite:
            raise ExportError(f"{out} is not empty; pass --overwrite to replace it")
        shutil.rmtree(out)
    (out / "images").mkdir(parents=True, exist_ok=True)
    return out


def export(config: ExportConfig) -> ExportSummary:
    """Build the dataset (see the module docstring); nothing is written before every trace has been read."""
    episodes = find_episodes(config.runs)
    rows, sources, requests, recovery = [], [], [], []
    for index, folder in enumerate(episodes):
        trace = EpisodeTrace.open(folder)
        ep = trace.episode
        eid = _episode_id(trace, index)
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
        if trace.status != "finished" or trace.success is not True:
            src["reason"] = "not a successful finished episode" if trace.status == "finished" else trace.status
            continue
        kept, src["dropped"] = select_turns(trace.turns, config.recovery)
        src["used"], src["kept"] = bool(kept), len(kept)
        if not kept:
            src["reason"] = "no turn kept"
        for sel in kept:
            t = sel.turn
            request = turn_request(trace, t)
            images = [f"images/{eid}/{p.name}" for p in request.images]
            row = {
                "id": f"{eid}_t{t.turn:04d}",
                "messages": json.dumps(request.messages),
                "tools": json.dumps(request.tools),
                "images": images,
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
    out = _prepare_out(config)
    _write(out, config, rows, requests, sources, recovery)
    splits = {s: sum(1 for r in rows if r["split"] == s) for s in ("train", "ood")}
    used = sum(1 for s in sources if s["used"])
    return ExportSummary(str(out), splits, used, len(sources) - used, len(recovery))


def _count_tokens(config: ExportConfig, rows: list[dict[str, Any]], requests: list[Any]) -> None:
    if not config.processor:
        return
    from PIL import Image
    from transformers import AutoProcessor

    from waa.train.encode import encode_row, ensure_tool_template

    processor = AutoProcessor.from_pretrained(config.processor)
    ensure_tool_template(processor)
    for row, req in zip(rows, requests, strict=True):
        images = [Image.open(p) for p in req.images]
        row["tokens"] = len(encode_row(processor, {**row, "images": images})["input_ids"])


def _write(out: Path, config: ExportConfig, rows, requests, sources, recovery) -> None:
    from waa.train.hf import save_hf

    for row, req in zip(rows, requests, strict=True):
        for src, rel in zip(req.images, row["images"], strict=True):
            (out / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(src, out / rel)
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
