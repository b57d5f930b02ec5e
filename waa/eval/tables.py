"""Aggregates and Markdown tables in the layout of the paper's tables 1–3.

* LIBERO-Pro (table 1): Object / Goal / Spatial x Pos. (``*_swap``) / Task (``*_task``) + Avg.
* robosuite: one row per task (lift / stack / restack) + Average.
* Cost: per-episode means of API cost, model calls, time, input and output tokens.

Success rates are percentages of episodes; "Avg." is the mean of the split rates shown
(the paper's definition; with equal episodes per split it equals the pooled rate). A cell
also gives ``k/n`` so a reader sees how many episodes back it; splits without episodes are "—".
"""

from __future__ import annotations

import statistics
from dataclasses import dataclass

from waa.eval.results import EpisodeRow

LIBERO_PRO_COLUMNS = [
    (f"libero_pro/{family}_{pert}", family.capitalize(), label)
    for family in ("object", "goal", "spatial")
    for pert, label in (("swap", "Pos."), ("task", "Task"))
]
ROBOSUITE_ROWS = [
    ("robosuite/lift", "Cube lift"),
    ("robosuite/stack", "Cube stack"),
    ("robosuite/restack", "Cube restack"),
]
DASH = "—"


@dataclass(frozen=True)
class Rate:
    """Successes out of episodes."""

    successes: int
    episodes: int

    @property
    def percent(self) -> float:
        return 100.0 * self.successes / self.episodes if self.episodes else float("nan")

    def cell(self) -> str:
        return f"{self.percent:.1f} ({self.successes}/{self.episodes})" if self.episodes else DASH


def rates_by(rows: list[EpisodeRow], key: str = "split") -> dict[str, Rate]:
    """Success per ``split`` (or per ``task``), in first-seen order."""
    out: dict[str, list[bool]] = {}
    for r in rows:
        out.setdefault(getattr(r, key), []).append(r.success)
    return {k: Rate(sum(v), len(v)) for k, v in out.items()}


def mean_of_rates(rates: list[Rate]) -> float | None:
    """Mean of the percentages of the rates that have episodes (``None`` if none do)."""
    ps = [r.percent for r in rates if r.episodes]
    return statistics.fmean(ps) if ps else None


def _fmt(x: float | None, digits: int = 1) -> str:
    return DASH if x is None else f"{x:.{digits}f}"


def libero_pro_table(runs: list[tuple[str, list[EpisodeRow]]]) -> str:
    """Table 1's layout, one row per run."""
    head = "| Method | " + " | ".join(f"{fam} {lab}" for _, fam, lab in LIBERO_PRO_COLUMNS) + " | Avg. |"
    lines = [head, "|---" + "|---:" * (len(LIBERO_PRO_COLUMNS) + 1) + "|"]
    for label, rows in runs:
        rates = rates_by(rows)
        cells = [rates.get(split, Rate(0, 0)) for split, _, _ in LIBERO_PRO_COLUMNS]
        lines.append(f"| {label} | " + " | ".join(c.cell() for c in cells) + f" | {_fmt(mean_of_rates(cells))} |")
    return "\n".join(lines)


def robosuite_table(runs: list[tuple[str, list[EpisodeRow]]]) -> str:
    """The robosuite table's layout: tasks as rows, one column per run, then the average."""
    lines = ["| Task | " + " | ".join(label for label, _ in runs) + " |", "|---" + "|---:" * len(runs) + "|"]
    per_run = [rates_by(rows, "task") for _, rows in runs]
    for task, name in ROBOSUITE_ROWS:
        lines.append(f"| {name} | " + " | ".join(r.get(task, Rate(0, 0)).cell() for r in per_run) + " |")
    avgs = [mean_of_rates([r.get(t, Rate(0, 0)) for t, _ in ROBOSUITE_ROWS]) for r in per_run]
    lines.append("| Average | " + " | ".join(_fmt(a) for a in avgs) + " |")
    return "\n".join(lines)


@dataclass(frozen=True)
class CostSummary:
    """Per-episode means; ``None`` where no episode reported the quantity."""

    episodes: int
    cost_usd: float | None
    model_calls: float | None
    wall_s: float | None
    input_ktokens: float | None
    output_ktokens: float | None
    turns: float | None
    physical_ops: float | None


def _mean(values: list[float | None], scale: float = 1.0) -> float | None:
    vs = [v for v in values if v is not None]
    return statistics.fmean(vs) / scale if vs else None


def cost_summary(rows: list[EpisodeRow]) -> CostSummary:
    return CostSummary(
        episodes=len(rows),
        cost_usd=_mean([r.cost_usd for r in rows]),
        model_calls=_mean([r.model_calls for r in rows]),
        wall_s=_mean([r.wall_s for r in rows]),
        input_ktokens=_mean([r.input_tokens for r in rows], 1000.0),
        output_ktokens=_mean([r.output_tokens for r in rows], 1000.0),
        turns=_mean([r.turns for r in rows]),
        physical_ops=_mean([r.physical_ops for r in rows]),
    )


def cost_table(runs: list[tuple[str, list[EpisodeRow]]]) -> str:
    """The cost table's layout (per-episode means), plus turns and physical operations."""
    lines = [
        "| Method | Episodes | API cost ($) | Model calls | Time (s) | Input token (K) | Output token (K) "
        "| Turns | Physical ops |",
        "|---" + "|---:" * 8 + "|",
    ]
    for label, rows in runs:
        c = cost_summary(rows)
        lines.append(
            f"| {label} | {c.episodes} | {_fmt(c.cost_usd, 4)} | {_fmt(c.model_calls, 2)} | {_fmt(c.wall_s, 2)} "
            f"| {_fmt(c.input_ktokens, 2)} | {_fmt(c.output_ktokens, 2)} | {_fmt(c.turns, 1)} "
            f"| {_fmt(c.physical_ops, 1)} |"
        )
    return "\n".join(lines)


def per_task_table(rows: list[EpisodeRow]) -> str:
    """Success, mean turns and time per task."""
    lines = ["| Task | Success | Mean turns | Mean time (s) |", "|---|---:|---:|---:|"]
    by_task: dict[str, list[EpisodeRow]] = {}
    for r in rows:
        by_task.setdefault(r.task, []).append(r)
    for task, rs in by_task.items():
        rate = Rate(sum(r.success for r in rs), len(rs))
        lines.append(
            f"| {task} | {rate.cell()} | {statistics.fmean(r.turns for r in rs):.1f} "
            f"| {statistics.fmean(r.wall_s for r in rs):.1f} |"
        )
    return "\n".join(lines)


#: Order and labels of the skill settings of the paper's table 1.
SKILL_SETTINGS = ("zero-shot", "seed skills", "evolved skills")


def skill_setting(rows: list[EpisodeRow]) -> str:
    """``zero-shot`` (no library), ``seed skills`` (the shipped seed library) or ``evolved skills``,
    from the library each row recorded (``name``/``version``/``hash``); several libraries are listed."""
    libs = {_library_key(getattr(r, "skills", None)) for r in rows} or {None}
    labels = sorted(_setting_label(k) for k in libs)
    return " + ".join(labels)


def _library_key(skills: dict | None) -> tuple[str, str, str] | None:
    if not skills:
        return None
    return (str(skills.get("name", "")), str(skills.get("version", "")), str(skills.get("hash", ""))[:15])


def _setting_label(key: tuple[str, str, str] | None) -> str:
    if key is None:
        return SKILL_SETTINGS[0]
    name, version, digest = key
    kind = SKILL_SETTINGS[1] if name == "seed" else SKILL_SETTINGS[2]
    return f"{kind} ({name} v{version}, {digest})"


def skill_settings_table(runs: list[tuple[str, list[EpisodeRow]]]) -> str:
    """Table 1 with one row per run labelled by its skill setting, zero-shot first, then seed, then evolved."""

    def order(item: tuple[str, list[EpisodeRow]]) -> int:
        label = skill_setting(item[1])
        return next((i for i, k in enumerate(SKILL_SETTINGS) if label.startswith(k)), len(SKILL_SETTINGS))

    ranked = sorted(runs, key=order)
    return libero_pro_table([(f"{skill_setting(rows)}: {label}", rows) for label, rows in ranked])


def failures_list(rows: list[EpisodeRow]) -> str:
    """A bullet per failed episode with its reason."""
    fails = [r for r in rows if not r.success]
    if not fails:
        return "No failures."
    return "\n".join(
        f"- {r.task} init {r.init_index} [{r.status}]: {' '.join((r.failure_reason or '?').split())[:200]}"
        for r in fails
    )
