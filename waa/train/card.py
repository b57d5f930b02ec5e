"""The dataset card: examples per split and per tool, token lengths, sources, selection, privilege, the
review of recovery segments, and how the sample inputs were made from the recorded requests."""

from __future__ import annotations

import json
import statistics
from collections import Counter
from typing import Any

from waa.train.chat_template import LLAMAFACTORY_SETTINGS


def _lengths(values: list[int]) -> dict[str, float]:
    if not values:
        return {}
    return {
        "min": min(values),
        "mean": round(statistics.fmean(values), 1),
        "median": statistics.median(values),
        "max": max(values),
    }


def card_stats(
    rows: list[dict[str, Any]],
    sources: list[dict[str, Any]],
    settings: dict[str, Any],
    review: dict[str, Any] | None = None,
    inputs: dict[str, int] | None = None,
) -> dict[str, Any]:
    """Figures of the card (also written as ``card.json``).

    Args:
        rows: The examples.
        sources: One entry per episode found.
        settings: The export's settings.
        review: ``{"segments": [...], "applied": [ids], "unknown_decisions": [ids]}`` (:mod:`waa.train.review`).
        inputs: How the sample inputs differ from the recorded requests (lines and messages removed, rewordings).
    """
    splits: dict[str, Any] = {}
    for split in sorted({r["split"] for r in rows} | {"train", "ood"}):
        mine = [r for r in rows if r["split"] == split]
        splits[split] = {
            "examples": len(mine),
            "episodes": len({r["episode"] for r in mine}),
            "per_tool": dict(sorted(Counter(r["tool"] for r in mine).items())),
            "recovery_examples": sum(1 for r in mine if r["recovery"]),
            "tokens": _lengths([r["tokens"] for r in mine if r.get("tokens") is not None]),
            "user_chars": _lengths([r["user_chars"] for r in mine]),
        }
    dropped: Counter[str] = Counter()
    for s in sources:
        dropped.update(s.get("dropped") or {})
    return {
        "settings": settings,
        "splits": splits,
        "sources": sources,
        "pilots": dict(Counter(s["pilot"] for s in sources if s["used"])),
        "privileged_episodes": sum(1 for s in sources if s["used"] and s["privileged"]),
        "dropped_turns": dict(sorted(dropped.items())),
        "skipped_episodes": [s for s in sources if not s["used"]],
        "review": review or {"segments": [], "applied": [], "unknown_decisions": []},
        "inputs": inputs or {},
    }


def card_markdown(name: str, stats: dict[str, Any]) -> str:
    """The README.md of the dataset folder."""
    st = stats["settings"]
    lines = [
        "---",
        f"pretty_name: {name}",
        "task_categories: [image-text-to-text]",
        "tags: [robotics, tool-calling, waa]",
        "---",
        f"# {name}",
        "",
        "Main-agent decisions of waa episodes (`waa sft export`): each example pairs the pre-action Canvas, the",
        "instruction, the control context and any skill guidance of the turn's recorded request with the executed",
        "tool call, written as `<tool_call>{json}</tool_call>`; earlier turns' model text is not in any input.",
        f"Teacher text (OBSERVED / INTENT) {'is KEPT in the targets' if st['keep_reasoning'] else 'is dropped'}; "
        + (
            "the prompt asks for it, as recorded."
            if st["keep_reasoning"]
            else "the prompt's answer format asks for the call alone."
        ),
        "Recovery segments enter only when accepted in a review (`review.json`, `review/index.html`; "
        "`waa sft review`); see below.",
        f"In-domain (train) inits: `{st['in_domain']}`; every other init goes to `ood`.",
        "",
        "| split | examples | episodes | recovery | tokens min / mean / max | user text chars mean |",
        "| --- | ---: | ---: | ---: | --- | ---: |",
    ]
    for split, s in stats["splits"].items():
        tok = s["tokens"]
        if tok:
            tok_txt = f"{tok['min']} / {tok['mean']} / {tok['max']}"
        else:
            tok_txt = "n/a (export without --processor)" if s["examples"] else "-"
        chars = s["user_chars"].get("mean", 0)
        lines.append(
            f"| {split} | {s['examples']} | {s['episodes']} | {s['recovery_examples']} | {tok_txt} | {chars} |"
        )
    lines += ["", "## Examples per tool", "", "| tool | " + " | ".join(stats["splits"]) + " |"]
    lines.append("| --- |" + " ---: |" * len(stats["splits"]))
    tools = sorted({t for s in stats["splits"].values() for t in s["per_tool"]})
    for t in tools:
        lines.append(f"| {t} | " + " | ".join(str(s["per_tool"].get(t, 0)) for s in stats["splits"].values()) + " |")
    used = [s for s in stats["sources"] if s["used"]]
    lines += [
        "",
        "## Sources",
        "",
        f"{len(used)} episodes used, {len(stats['skipped_episodes'])} skipped; pilots: "
        + ", ".join(f"{k} ({v})" for k, v in stats["pilots"].items()),
        "",
    ]
    if stats["privileged_episodes"]:
        lines += [
            f"**Privileged:** {stats['privileged_episodes']} of {len(used)} episodes used privileged simulator "
            "backends (e.g. sim grounding / point clouds) while recording; the examples hold only what the pilot "
            "was shown, but the feedback in their control context came from those backends.",
            "",
        ]
    lines += ["Dropped turns: " + (", ".join(f"{k} {v}" for k, v in stats["dropped_turns"].items()) or "none"), ""]
    lines += [
        "| episode | task | init | pilot | split | kept | privileged |",
        "| --- | --- | ---: | --- | --- | ---: | --- |",
    ]
    for s in used:
        lines.append(
            f"| {s['episode']} | {s['task']} | {s['init']} | {s['pilot']} | {s['split']} | {s['kept']} | "
            f"{'yes' if s['privileged'] else 'no'} |"
        )
    for s in stats["skipped_episodes"]:
        lines.append(f"| {s['episode']} | {s['task']} | {s['init']} | {s['pilot']} | skipped: {s['reason']} | 0 | |")
    lines += _review_lines(stats["review"])
    lines += _input_lines(stats["inputs"], st["keep_reasoning"])
    present = [s for s, v in stats["splits"].items() if v["examples"]]
    lines += [
        "",
        "## Files",
        "",
        f"- `{name}_<split>.json`: LLaMA-Factory ShareGPT (`messages`, `system`, `images`), registered in "
        f"`dataset_info.json` for the non-empty splits ({', '.join(present) or 'none'}); the `system` text ends "
        "with waa's tools block and there is no `tools` column, so LLaMA-Factory renders the prompt exactly as "
        "waa's chat template does (one text for training and serving). LLaMA-Factory 0.9.5 settings that "
        "reproduce it, per base model: "
        + "; ".join(
            f"{kind}: " + ", ".join(f"`{k}: {json.dumps(v)}`" for k, v in cfg.items())
            for kind, cfg in LLAMAFACTORY_SETTINGS.items()
        )
        + "; with `lora_target: all`, `freeze_vision_tower: true`;",
        "- `hf/`: the Hugging Face `datasets` copy (`load_from_disk`), images embedded; what `waa train` reads;",
        "- `images/`: one Canvas PNG per example; `review.json`, `review/`: the recovery review; "
        "`card.json`: these figures.",
        "",
    ]
    return "\n".join(lines)


def _review_lines(review: dict[str, Any]) -> list[str]:
    """The card's section on recovery segments: each with its default, its decision and who made it."""
    segments = review["segments"]
    lines = ["", "## Recovery segments (review)", ""]
    if not segments:
        return lines + ["No recovery segment in these episodes.", ""]
    applied = set(review["applied"])
    counts = Counter(s["decision"] for s in segments)
    lines += [
        f"{len(segments)} segments: {counts['accept']} accepted, {counts['reject']} rejected, {counts['pending']} "
        f"pending (left out until reviewed); {len(applied)} in this dataset.",
        "",
        "| segment | kind | episode | example turns | default — why | decision (by) | in the dataset |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for s in segments:
        turns = ", ".join(str(t["turn"]) for t in s["turns"] if t["role"] == "example") or "-"
        by = f" ({s['decided_by']})" if s["decided_by"] else ""
        note = f" — {s['note']}" if s["note"] else ""
        why = s["why"].replace("|", "/")
        lines.append(
            f"| {s['id']} | {s['kind']} | {s['episode']} | {turns} | {s['default']} — {why} | "
            f"{s['decision']}{by}{note} | {'yes' if s['id'] in applied else 'no'} |"
        )
    if review["unknown_decisions"]:
        lines += ["", f"Decisions for {len(review['unknown_decisions'])} segment(s) not in these traces were ignored."]
    return lines + [""]


def _input_lines(inputs: dict[str, int], keep_reasoning: bool) -> list[str]:
    """How the sample inputs were made from the recorded requests."""
    if not inputs:
        return []
    lines = [
        "## Inputs",
        "",
        f"- earlier turns' INTENT lines removed from the user text: {inputs.get('previous_intent_lines', 0)};",
        f"- recorded messages before the turn's own request left out: {inputs.get('history_messages', 0)};",
    ]
    if not keep_reasoning:
        lines.append(
            f"- examples whose answer-format wording was changed to ask for the call alone: "
            f"{inputs.get('reworded_examples', 0)}."
        )
    return lines
