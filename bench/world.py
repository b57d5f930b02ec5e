"""Benchmark of the world room: build+reset, observe(), physics step, point-cloud fusion.

Run: ``.venv/bin/python bench/world.py [--repeats N] [--tasks ...] [--smoke]``. Prints a table of medians
(``--smoke``: robosuite/lift, one repeat: a check that it runs).
"""

from __future__ import annotations

import argparse
import statistics
import time

import waa  # noqa: F401  (environment first)
from waa.world import make_world

TASKS = ["libero_pro/spatial_swap/0", "libero_pro/goal_task/3", "robosuite/lift"]


def timed(fn, repeats: int) -> list[float]:
    out = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--tasks", nargs="*", default=TASKS)
    ap.add_argument("--smoke", action="store_true", help="lift, 1 repeat (overrides --tasks and --repeats)")
    args = ap.parse_args()
    if args.smoke:
        args.tasks, args.repeats = ["robosuite/lift"], 1
    rows = []
    for task in args.tasks:
        t = time.perf_counter()
        world = make_world(task, 0)
        build = time.perf_counter() - t
        t = time.perf_counter()
        world.reset(task, 1)
        reset = time.perf_counter() - t
        row = {"task": task, "build+reset s": build, "reset s": reset}
        for size in (256, 512):
            world.observe(size=size)  # first call per size creates the GL context
            row[f"observe {size}² ms"] = 1e3 * statistics.median(
                timed(lambda s=size, w=world: w.observe(size=s), args.repeats)
            )
        row["step ms"] = 1e3 * statistics.median(timed(world._step, 50))
        world.scene_point_cloud(size=256)
        row["fuse 6 cams 256² ms"] = 1e3 * statistics.median(
            timed(lambda w=world: w.scene_point_cloud(size=256), args.repeats)
        )
        world.close()
        rows.append(row)
        print(f"done {task}", flush=True)
    keys = list(rows[0])
    print()
    print("| " + " | ".join(keys) + " |")
    print("|" + "---|" * len(keys))
    for r in rows:
        print(
            "| "
            + " | ".join(
                r[k] if isinstance(r[k], str) else f"{r[k]:.1f}" if r[k] >= 10 else f"{r[k]:.2f}" for k in keys
            )
            + " |"
        )
    print(
        "\nobserve = RGB + metric depth of the default cameras (agentview, wrist); step = one 20 Hz control"
        " step without camera observations; fuse = render 6 RGB-D views + lift + voxelise."
    )


if __name__ == "__main__":
    main()
