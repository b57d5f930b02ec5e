"""Evaluation-runner benchmark: episodes per hour with 1 and 2 workers, and the per-episode overhead.

A small fixed set, scripted pilot, one episode each: robosuite lift and stack and two LIBERO-Pro
tasks, with a 20-turn budget so a failing episode stays short. Each configuration runs into a
fresh folder (``runs/bench_eval/<name>``) with a fresh process per episode (the paper's protocol);
a third run puts two lift episodes in one process (``--episodes-per-process 2``) to show what
the fresh-process protocol costs.

Overheads per episode, from the rows: ``startup`` = process start until the worker has imported
waa (interpreter + mujoco/robosuite/LIBERO imports); ``build`` = scene build + harness set-up;
``rest`` = process time not spent in the episode (tear-down, the report, result hand-off).

``--smoke`` runs the smallest set that still goes through every path: one lift episode with
1 worker (no 2-worker run), a 3-turn budget, and the two-episode reuse run (~15 s here).

Run: ``.venv/bin/python bench/eval.py [--out runs/bench_eval] [--max-turns 20] [--smoke]``; the last line is
``episodes/h (fresh process per episode): 1 worker N | 2 workers M``.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import time
from pathlib import Path

import waa  # noqa: F401
from waa.episode.config import EpisodeConfig
from waa.eval import EvalConfig, run_eval
from waa.eval.results import read_rows

TASKS = ("robosuite/lift", "robosuite/stack", "libero_pro/object_swap/0", "libero_pro/goal_swap/1")


def _run(name: str, out: Path, **kw) -> tuple[float, list]:
    folder = out / name
    shutil.rmtree(folder, ignore_errors=True)
    t = time.monotonic()
    s = run_eval(EvalConfig(out=str(folder), **kw), bar=False, echo=lambda m: print("  " + m, flush=True))
    wall = time.monotonic() - t
    assert s.complete, f"{name} did not complete"
    return wall, read_rows(folder)


def _episode(max_turns: int) -> EpisodeConfig:
    """The default episode document with a turn budget of ``max_turns``."""
    doc = EpisodeConfig().to_dict()
    doc["harness"]["control"]["max_turns"] = max_turns
    return EpisodeConfig.from_dict(doc)


def _mean(xs) -> float:
    xs = [x for x in xs if x is not None]
    return statistics.fmean(xs) if xs else float("nan")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="runs/bench_eval")
    ap.add_argument("--max-turns", type=int, default=20)
    ap.add_argument("--smoke", action="store_true", help="one lift episode, 1 worker, 3 turns (a check that it runs)")
    args = ap.parse_args()
    out = Path(args.out)
    tasks, worker_counts = (("robosuite/lift",), (1,)) if args.smoke else (TASKS, (1, 2))
    max_turns = 3 if args.smoke else args.max_turns
    episode = _episode(max_turns)
    common = dict(tasks=tasks, episodes_per_task=1, inits=(3,), episode=episode)
    print(
        f"machine: {os.cpu_count()} CPU cores; load average before {os.getloadavg()[0]:.2f} (wall times grow with load)"
    )
    print(f"set: {', '.join(tasks)}; scripted pilot; 1 episode each at init 3; max {max_turns} turns\n")
    results = {}
    for workers in worker_counts:
        print(f"{workers} worker(s):", flush=True)
        wall, rows = _run(f"workers_{workers}", out, workers=workers, **common)
        results[workers] = (wall, rows)
    print("\nreuse (2 lift episodes in one process):", flush=True)
    reuse_wall, reuse_rows = _run(
        "reuse", out, tasks=("robosuite/lift",), episodes_per_task=2, inits=(3, 4), episodes_per_process=2,
        episode=episode,
    )  # fmt: skip

    rate = {w: f"{3600 * len(rows) / wall:.0f}" for w, (wall, rows) in results.items()}
    print("\n| workers | episodes | successes | wall (s) | episodes / hour | mean episode (s) |")
    print("|---:|---:|---:|---:|---:|---:|")
    for workers, (wall, rows) in results.items():
        print(
            f"| {workers} | {len(rows)} | {sum(r.success for r in rows)} | {wall:.0f} | {rate[workers]} "
            f"| {_mean(r.wall_s for r in rows):.1f} |"
        )
    rows = results[1][1]
    print("\nper-episode overhead, 1 worker (s):")
    print("| task | startup | build | episode (incl. build) | process | rest |")
    print("|---|---:|---:|---:|---:|---:|")
    for r in rows:
        rest = (r.process_s or 0) - (r.startup_s or 0) - r.wall_s
        print(f"| {r.task} | {r.startup_s:.1f} | {r.build_s:.1f} | {r.wall_s:.1f} | {r.process_s:.1f} | {rest:.1f} |")
    st, bd = _mean(r.startup_s for r in rows), _mean(r.build_s for r in rows)
    print(f"mean: startup {st:.1f} s + build {bd:.1f} s per fresh-process episode")
    a, b = reuse_rows
    print(
        f"\none process, two lift episodes: first startup {a.startup_s:.1f} s, build {a.build_s:.1f} s; "
        f"second startup 0 s, build {b.build_s:.1f} s; run wall {reuse_wall:.0f} s"
    )
    print(f"\nload average after: {os.getloadavg()[0]:.2f}")
    print(f"episodes/h (fresh process per episode): 1 worker {rate[1]} | 2 workers {rate.get(2, '-')}")


if __name__ == "__main__":
    main()
