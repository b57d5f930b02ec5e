"""Harness time per turn, by tool class, over scripted episodes.

Runs the scripted pilot on each task and reads every turn's ``timing`` from the trace's
``turns.jsonl`` (so the figures do not depend on the episode loop's internals):

* query / proposal / execution: the tool call's own time (``tool_s``), grouped by the
  called tool's class (:class:`waa.tools.definition.ToolClass`);
* canvas: the observation that precedes every turn (``observe_s``: state snapshot + Canvas).

CPU figures (less inflated by the load of a shared machine than wall times): the Canvas's own
(``canvas_cpu_s`` of the trace) and each tool call's, taken around ``Harness.call`` here. They
are printed on the line before the last, with the load average before and after.

It also prints each episode's success, turns, wall time and simulated seconds (from the
first turn's recorded state to the last turn's, so the last turn's own motion is not in it).
The last line is ``median harness ms per turn: query Q | proposal P | execution E | canvas C``.

Run: ``.venv/bin/python bench/turn.py [--tasks robosuite/stack ...] [--init 0] [--panel-size paper] [--smoke]``
(``--smoke``: one robosuite/lift episode: a check that it runs; ``--panel-size``: px, ``default`` or ``paper``).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
from contextlib import contextmanager
from pathlib import Path

DEFAULT_TASKS = [
    "robosuite/lift",
    "robosuite/stack",
    "robosuite/restack",
    "libero_pro/spatial_swap/0",
    "libero_pro/goal_task/3",
]
CLASSES = ("query", "proposal", "execution")


def _sim_time(folder: Path, state: str) -> float:
    """Simulated time (s) of a recorded turn's state (MuJoCo's flattened state starts with it)."""
    import numpy as np

    with np.load(folder / state, allow_pickle=False) as z:
        return float(z["mujoco"][0])


@contextmanager
def tool_cpu(out: list[float]):
    """Appends the CPU seconds of every ``Harness.call`` made inside the block to ``out``."""
    from waa.harness.session import Harness
    from waa.stopwatch import Stopwatch

    original = Harness.call

    def call(self, name, arguments):
        sw = Stopwatch()
        try:
            return original(self, name, arguments)
        finally:
            out.append(sw.total()["cpu"])

    Harness.call = call
    try:
        yield
    finally:
        Harness.call = original


def run_task(task: str, init: int, out: Path, panel_size: int | None = None) -> dict:
    """One scripted episode (at ``panel_size`` px panels, default the workspace's); per-class tool times,
    Canvas times and episode figures."""
    import waa  # noqa: F401  (environment first)
    from waa.agents.pilot import make_pilot
    from waa.episode.config import EpisodeConfig
    from waa.episode.loop import run_task as run_episode

    doc = {"harness": {"workspace": {"panel_size": panel_size}}} if panel_size else {}
    call_cpu: list[float] = []
    with tool_cpu(call_cpu):
        res = run_episode(task, init, make_pilot("scripted"), out, config=EpisodeConfig.from_dict(doc))
    times: dict[str, list[float]] = {k: [] for k in (*CLASSES, "canvas")}
    cpu: dict[str, list[float]] = {k: [] for k in (*CLASSES, "canvas")}
    records = [json.loads(line) for line in (out / "turns.jsonl").read_text().splitlines()]
    called = [r for r in records if r["call"].get("status") != "format_error"]  # those ran Harness.call
    tool_cpu_of = dict(zip(map(id, called), call_cpu, strict=False)) if len(called) == len(call_cpu) else {}
    for rec in records:
        t = rec["timing"]
        times["canvas"].append(t["observe_s"])
        if "canvas_cpu_s" in t:
            cpu["canvas"].append(t["canvas_cpu_s"])
        if rec["call"].get("class") in times:
            times[rec["call"]["class"]].append(t["tool_s"])
            if id(rec) in tool_cpu_of:
                cpu[rec["call"]["class"]].append(tool_cpu_of[id(rec)])
    sim_s = _sim_time(out, records[-1]["state"]) - _sim_time(out, records[0]["state"]) if records else 0.0
    return {
        "task": task,
        "success": res.success,
        "turns": res.turns,
        "wall_s": res.wall_s,
        "sim_s": sim_s,
        "times": times,
        "cpu": cpu,
    }


def _med_ms(xs: list[float]) -> str:
    return f"{statistics.median(xs) * 1e3:.0f}" if xs else "-"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", nargs="*", default=DEFAULT_TASKS)
    ap.add_argument("--init", type=int, default=0)
    ap.add_argument("--out", help="episode folders (default: a temporary folder)")
    ap.add_argument("--smoke", action="store_true", help="one robosuite/lift episode (overrides --tasks)")
    ap.add_argument("--panel-size", help="Canvas panel edge: px, or default / paper (1024) (default: the workspace's)")
    ap.add_argument("--json", help="also write the rows and the medians (ms) to this JSON file")
    args = ap.parse_args()
    from waa.config_flags import IntArg
    from waa.workspace.builder import PANEL_SIZES

    panel = IntArg(64, presets=PANEL_SIZES)(args.panel_size) if args.panel_size else None
    if args.smoke:
        args.tasks = ["robosuite/lift"]
    base = Path(args.out or tempfile.mkdtemp(prefix="bench_turn_"))
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores (wall times grow with load)")
    print("| task | ok | turns | episode wall s | simulated s | query ms | proposal ms | execution ms | canvas ms |")
    print("|---|---|---|---|---|---|---|---|---|")
    pooled: dict[str, list[float]] = {k: [] for k in (*CLASSES, "canvas")}
    pooled_cpu: dict[str, list[float]] = {k: [] for k in (*CLASSES, "canvas")}
    load_before = os.getloadavg()[0]
    rows = []
    for task in args.tasks:
        r = run_task(task, args.init, base / task.replace("/", "_"), panel)
        for k, v in r["times"].items():
            pooled[k] += v
        for k, v in r["cpu"].items():
            pooled_cpu[k] += v
        cells = " | ".join(f"{_med_ms(r['times'][k])} ({_med_ms(r['cpu'][k])})" for k in (*CLASSES, "canvas"))
        ok = "yes" if r["success"] else "no"
        rows.append({"task": task, "success": r["success"], "turns": r["turns"], "wall_s": round(r["wall_s"], 2)})
        print(f"| {task} | {ok} | {r['turns']} | {r['wall_s']:.1f} | {r['sim_s']:.1f} | {cells} |", flush=True)
    print(f"load average after: {os.getloadavg()[0]:.2f}; cells: median wall ms (CPU ms)")
    q, p, e, c = (_med_ms(pooled_cpu[k]) for k in (*CLASSES, "canvas"))
    print(f"median harness CPU ms per turn: query {q} | proposal {p} | execution {e} | canvas {c}")
    q, p, e, c = (_med_ms(pooled[k]) for k in (*CLASSES, "canvas"))
    if args.json:
        doc = {
            "panel_size": panel,
            "tasks": rows,
            "load_before": round(load_before, 2),
            "load_after": round(os.getloadavg()[0], 2),
            "median_ms": {k: round(statistics.median(v) * 1e3) for k, v in pooled.items() if v},
            "median_cpu_ms": {k: round(statistics.median(v) * 1e3) for k, v in pooled_cpu.items() if v},
        }
        Path(args.json).write_text(json.dumps(doc, indent=1) + "\n")
    print(f"median harness ms per turn: query {q} | proposal {p} | execution {e} | canvas {c}")


if __name__ == "__main__":
    main()
