"""Benchmark of the tools and traces rooms: dispatch overhead, prompt size, trace cost per turn.

Run: ``.venv/bin/python bench/tools_traces.py [--turns 50] [--size 512] [--smoke]`` (``--smoke``: 3 turns
of a 128 px Canvas, 50 timed dispatches: a check that it runs). The Canvas is a real
render of ``robosuite/lift`` tiled three panels wide (like NOW + Contact Front/Side), the state
is the real ``World.get_state()``; every turn is fsynced as in an episode. Prints medians.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import waa  # noqa: F401  (first: it sets one BLAS thread, as the `waa` command runs, before numpy loads BLAS)

# isort: split
import numpy as np

from waa.tools import Feedback, imagination_registry, main_registry, run_tool, skill_registry
from waa.traces import EpisodeInfo, EpisodeTrace, EpisodeWriter, write_report
from waa.workspace.control import ControlContext
from waa.world import make_world


def _median_us(fn, n: int = 2000) -> float:
    times = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1e6


def bench_dispatch(n: int = 2000) -> None:
    regs = [main_registry(), imagination_registry(), skill_registry()]
    ok = lambda args: Feedback(True, "ok")  # noqa: E731
    for reg in regs:
        reg.bind_all({n: ok for n in reg.names()})
    t = time.perf_counter()
    schemas = [r.openai_tools() for r in regs]
    schema_ms = (time.perf_counter() - t) * 1e3
    chars = sum(len(str(s)) for s in schemas[0])
    print(f"schemas of all 19 tools: {schema_ms:.2f} ms; main registry tools list {chars} chars")
    main = regs[0]
    valid = '{"point_id":"point_2","offset_xyz_m":[0,0,0.1]}'
    invalid = '{"point_id":"point_2","offset_xyz_m":[0]}'
    good = _median_us(lambda: run_tool(main, "preview_pose", valid), n)
    bad = _median_us(lambda: run_tool(main, "preview_pose", invalid), n)
    print(f"run_tool preview_pose: valid {good:.1f} us, invalid {bad:.1f} us (median)")


def bench_context(turns: int) -> None:
    ctx = ControlContext()
    for i in range(turns):
        if i % 3 == 0:
            ctx.references.add("action", None, f"grasp seed_{i}")
        msg = f"action_{i} executed: TCP now at [0.512, -0.031, 0.142], gripper open 7.9 cm, plan 1.3 s"
        ctx.record("execute_action", {"action_id": f"action_{i}"}, True, msg, i % 2 == 0)
    text = ctx.render()
    print(f"control context after {turns} turns: {len(text)} chars, {len(text.splitlines())} lines")


def bench_traces(turns: int, size: int) -> None:
    world = make_world("robosuite/lift", 0)
    try:
        rgb = world.observe(["agentview"], size).frames["agentview"].rgb
        state = world.get_state()
    finally:
        world.close()
    canvas = np.concatenate([rgb, rgb[:, ::-1], rgb[::-1]], axis=1)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "ep"
        w = EpisodeWriter(folder, EpisodeInfo("robosuite/lift", 0, "lift the cube", {"name": "bench"}))
        ctx = ControlContext()
        times = []
        for i in range(turns):
            fb = Feedback(True, f"turn {i}", {"tcp": [0.5, 0.0, 0.1]}, moved_robot=True)
            ctx.record("rotate_tcp_delta", {"angle_deg": 5.0}, True, fb.message, True)
            t = time.perf_counter()
            w.record_turn(
                prompt=ctx.render(),
                call={"name": "rotate_tcp_delta", "arguments": {"angle_deg": 5.0}},
                feedback=fb,
                canvas=canvas,
                state=state,
                context=ctx.snapshot(),
            )
            times.append(time.perf_counter() - t)
        w.finish(success=True)
        png = statistics.median(p.stat().st_size for p in (folder / "canvas").iterdir()) / 1e3
        npz = statistics.median(p.stat().st_size for p in (folder / "states").iterdir()) / 1e3
        line = (folder / "turns.jsonl").stat().st_size / turns / 1e3
        print(
            f"trace turn ({canvas.shape[1]}x{canvas.shape[0]} Canvas, fsync): median "
            f"{statistics.median(times) * 1e3:.1f} ms, max {max(times) * 1e3:.1f} ms; "
            f"PNG {png:.0f} kB, state {npz:.1f} kB, turns.jsonl {line:.1f} kB/turn"
        )
        t = time.perf_counter()
        trace = EpisodeTrace.open(folder)
        open_ms = (time.perf_counter() - t) * 1e3
        t = time.perf_counter()
        write_report(trace)
        report_ms = (time.perf_counter() - t) * 1e3
        print(f"open {len(trace)} turns: {open_ms:.1f} ms; HTML report: {report_ms:.1f} ms")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--turns", type=int, default=50)
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--smoke", action="store_true", help="3 turns, 128 px, 50 dispatches (overrides the sizes)")
    a = ap.parse_args()
    if a.smoke:
        a.turns, a.size = 3, 128
    bench_dispatch(50 if a.smoke else 2000)
    bench_context(a.turns)
    bench_traces(a.turns, a.size)


if __name__ == "__main__":
    main()
