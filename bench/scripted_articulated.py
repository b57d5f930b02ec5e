"""Success counts of the scripted pilot on the LIBERO-Pro goal families with articulated
fixtures and pushes (drawers, stove knob, push, put into a drawer).

    .venv/bin/python bench/scripted_articulated.py --inits 0 1 2 --out /tmp/bench_art [--tasks ...]

One line per episode (task, init, success, turns, ops, wall time, the pilot's outcome),
then a success count per task. Episodes run one after another in this process.
``--smoke`` runs the first 4 turns of one episode (the first task, init 0): a check that it runs.
"""

from __future__ import annotations

import argparse
from collections import defaultdict
from pathlib import Path

from waa.agents.scripted.pilot import ScriptedPilot
from waa.episode.config import EpisodeConfig
from waa.episode.loop import run_task

TASKS = [f"libero_pro/goal_{s}/{i}" for s in ("swap", "task") for i in (0, 3, 5, 7)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", nargs="*", default=TASKS)
    ap.add_argument("--inits", nargs="*", type=int, default=[0, 1, 2])
    ap.add_argument("--out", default="runs/bench_articulated")
    ap.add_argument("--smoke", action="store_true", help="4 turns of one episode (overrides --tasks and --inits)")
    a = ap.parse_args()
    config = None
    if a.smoke:
        a.tasks, a.inits = a.tasks[:1], [0]
        doc = EpisodeConfig().to_dict()
        doc["harness"]["control"]["max_turns"] = 4
        config = EpisodeConfig.from_dict(doc)
    wins: dict[str, list[int]] = defaultdict(list)
    for task in a.tasks:
        for init in a.inits:
            pilot = ScriptedPilot()
            r = run_task(task, init, pilot, Path(a.out) / task.replace("/", "_") / f"init_{init}", config)
            wins[task].append(int(r.success))
            print(
                f"{task:28s} init {init}  {'OK  ' if r.success else 'FAIL'} turns {r.turns:2d} ops {r.physical_ops:2d} "
                f"{r.wall_s:6.1f} s  {pilot.outcome or r.failure_reason}",
                flush=True,
            )
    for task, w in wins.items():
        print(f"{task:28s} {sum(w)}/{len(w)}")


if __name__ == "__main__":
    main()
