"""The dataset card: examples per split and per tool, token lengths, sources, selection, privilege."""

from __future__ import annotations

import statistics
from collections import Counter
from typing import Any


def _lengths(values: list[int]) -> dict[str, float]:
    if not values:
        return {}
    return {
        "min": min(values),
        "mean": round(statistics.fmean(values), 1),
        "median": statistics.median(values),
        "max": max(values),
    }


def card_stats(rows: list[dict[str, Any]], sources: list[dict[str, Any]], settings: dict[str, Any]) -> dict[str, Any]:
    """Figures of the card (also written as ``card.json``)."""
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
        "instruction, the control context and any skill guidance, exactly as recorded, with the executed tool call",
        "written as `<tool_call>{json}</tool_call>`.",
        f"Teacher text (OBSERVED / INTENT) {'is KEPT in the targets' if st['keep_reasoning'] else 'is dropped'}.",
        "Recovery segments "
        + ("are included (listed in recovery.jsonl for review)." if st["recovery"] else "are left out."),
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
    lines += [
        "",
        "## Files",
        "",
        "- `waa_pilot_<split>.json`: LLaMA-Factory ShareGPT (`messages`, `system`, `tools`, `images`), "
        "registered in `dataset_info.json`;",
        "- `hf/`: the Hugging Face `datasets` copy (`load_from_disk`), images embedded; what `waa train` reads;",
        "- `images/`: one Canvas PNG per example; `card.json`: these figures.",
        "",
    ]
    return "\n".join(lines)
