"""``waa compare RUN_A RUN_B``: two runs side by side, per split, with the differences.

Besides the rates, episodes present in both runs (same task and init) are paired: how many
both solved, only A, only B — the paired view is fairer when the runs cover different episodes.
"""

from __future__ import annotations

from pathlib import Path

from waa.eval.report import run_label
from waa.eval.results import EpisodeRow, read_rows
from waa.eval.tables import DASH, Rate, cost_table, mean_of_rates, rates_by, skill_settings_table


def _delta(a: Rate, b: Rate) -> str:
    if not a.episodes or not b.episodes:
        return DASH
    return f"{b.percent - a.percent:+.1f}"


def compare_rows(a: list[EpisodeRow], b: list[EpisodeRow], label_a: str = "A", label_b: str = "B") -> str:
    """Markdown: per-split success of A and B, B − A in points, and the paired counts."""
    ra, rb = rates_by(a), rates_by(b)
    splits = list(dict.fromkeys([*ra, *rb]))
    pa = {r.key: r for r in a}
    pb = {r.key: r for r in b}
    lines = [
        f"A = {label_a}", f"B = {label_b}", "",
        "| Split | A | B | B − A (pts) | paired | both | only A | only B | neither |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]  # fmt: skip
    for s in splits:
        x, y = ra.get(s, Rate(0, 0)), rb.get(s, Rate(0, 0))
        keys = [k for k in pa if k in pb and pa[k].split == s]
        both = sum(pa[k].success and pb[k].success for k in keys)
        only_a = sum(pa[k].success and not pb[k].success for k in keys)
        only_b = sum(pb[k].success and not pa[k].success for k in keys)
        lines.append(
            f"| {s} | {x.cell()} | {y.cell()} | {_delta(x, y)} | {len(keys)} | {both} | {only_a} | {only_b} "
            f"| {len(keys) - both - only_a - only_b} |"
        )
    avg_a = mean_of_rates([ra.get(s, Rate(0, 0)) for s in splits])
    avg_b = mean_of_rates([rb.get(s, Rate(0, 0)) for s in splits])
    d = DASH if avg_a is None or avg_b is None else f"{avg_b - avg_a:+.1f}"
    fa = DASH if avg_a is None else f"{avg_a:.1f}"
    fb = DASH if avg_b is None else f"{avg_b:.1f}"
    lines.append(f"| Avg. of splits | {fa} | {fb} | {d} | | | | | |")
    lines += ["", cost_table([("A", a), ("B", b)])]
    lines += ["", "By skill setting (the paper's table 1 layout):", "", skill_settings_table([("A", a), ("B", b)])]
    return "\n".join(lines)


def compare_runs(run_a: str | Path, run_b: str | Path) -> str:
    """Compare two run folders (see :func:`compare_rows`); both are read as recorded data (:func:`read_rows`).

    Raises:
        ResultsFormatError: A folder without results, or with no readable row.
        RecordedDataError: A refused ``results.jsonl`` or ``run.json`` (``FILE: reason``).
    """
    a, b = Path(run_a), Path(run_b)
    rows_a, rows_b = read_rows(a, require_rows=True), read_rows(b, require_rows=True)
    return compare_rows(rows_a, rows_b, f"{run_label(a)} ({a})", f"{run_label(b)} ({b})")
