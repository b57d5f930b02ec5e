"""Benchmark of the visual action workspace: Contact-view selection, each panel, the whole Canvas.

Run: ``.venv/bin/python bench/canvas.py [--repeats N] [--tasks ...]``. For every task and
point-cloud source it builds the world, runs one untimed warm-up turn (one-time setup:
EGL contexts, robot surface sampling, fixed camera lists, the sim source's static
scene), then times ``--repeats`` turns in which the arm has moved a little (so nothing
is reused that a real turn could not reuse), and prints medians in milliseconds.

Rows: ``sim`` (static scene cached: only the robot moved), ``sim*`` (the static scene
invalidated each turn, as after an object moved), ``rgbd`` (every rig camera
rendered every turn). Every turn draws a ghost at a nearby configuration. ``CPU ms``
is the process CPU time of the whole Canvas (all threads, the renderer's included):
on a shared machine it is the figure least distorted by other work.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

import waa  # noqa: F401  (environment first)
from waa.perception.source import make_source
from waa.workspace.builder import Overlays, VisualWorkspace
from waa.workspace.snapshot import sample_ghost_configuration
from waa.world import make_world

TASKS = ["libero_pro/spatial_swap/0", "libero_pro/goal_task/3", "libero_pro/object_swap/2"]
COLUMNS = [
    ("capture", "capture"),
    ("region", "region"),
    ("select", "select"),
    ("panel_now", "NOW"),
    ("panel_contact_front", "front"),
    ("panel_contact_side", "side"),
    ("panel_wrist", "wrist"),
    ("overlay_compose", "ovl+comp"),
    ("total", "CANVAS"),
]


def nudge_arm(world, rng: np.random.Generator, q0: np.ndarray) -> None:
    """Put the arm a few degrees away from ``q0`` (kinematics only; the bench's own turn change)."""
    import mujoco  # after waa has chosen the GL backend

    world.data.qpos[world.arm_qpos_adr] = q0 + rng.uniform(-0.03, 0.03, size=7)
    mujoco.mj_forward(world.model, world.data)


def bench_task(task: str, repeats: int) -> list[dict]:
    world = make_world(task, 0)
    rows = []
    try:
        q0 = world.data.qpos[world.arm_qpos_adr].copy()
        ghost = sample_ghost_configuration(q0, world.joint_limits)
        for label, source, invalidate in (("sim", "sim", False), ("sim*", "sim", True), ("rgbd", "rgbd", False)):
            ws = VisualWorkspace(make_source(source))
            rng = np.random.default_rng(0)
            t = time.perf_counter()
            ws.build_canvas(world, overlays=Overlays(ghost=ghost))
            setup = time.perf_counter() - t
            samples: dict[str, list[float]] = {k: [] for k, _ in COLUMNS}
            samples["cpu"] = []
            for _ in range(repeats):
                nudge_arm(world, rng, q0)
                if invalidate:
                    ws.source.invalidate()
                c0 = time.process_time()
                ws.build_canvas(world, overlays=Overlays(ghost=ghost))
                samples["cpu"].append(time.process_time() - c0)
                for k, _ in COLUMNS:
                    samples[k].append(ws.timings.get(k, 0.0))
            ws.close()
            row = {"task": task, "source": label, "first turn": setup}
            row.update({k: statistics.median(v) for k, v in samples.items()})
            rows.append(row)
        nudge_arm(world, np.random.default_rng(0), q0)
    finally:
        world.close()
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--tasks", nargs="*", default=TASKS)
    args = ap.parse_args()
    rows = [r for task in args.tasks for r in bench_task(task, args.repeats)]
    head = ["task", "source", "first turn"] + [h for _, h in COLUMNS] + ["CPU ms"]
    print(f"median ms over {args.repeats} turns (first turn = one-time setup + first capture, ms)")
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores (wall times grow with load)")
    print(" | ".join(f"{h:>10}" if i > 1 else f"{h:<26}"[: 26 if i == 0 else 6] for i, h in enumerate(head)))
    for r in rows:
        cells = [f"{r['task']:<26}", f"{r['source']:<6}", f"{r['first turn'] * 1e3:>10.0f}"]
        cells += [f"{r[k] * 1e3:>10.1f}" for k, _ in COLUMNS] + [f"{r['cpu'] * 1e3:>10.0f}"]
        print(" | ".join(cells))
    for src in ("sim", "sim*", "rgbd"):
        tot = [r["total"] for r in rows if r["source"] == src]
        sel = [r["select"] for r in rows if r["source"] == src]
        print(
            f"{src:<5} over tasks: Canvas median {statistics.median(tot) * 1e3:.0f} ms, "
            f"Contact-view selection median {statistics.median(sel) * 1e3:.1f} ms"
        )


if __name__ == "__main__":
    main()
