"""Benchmark of control-rate recording and the exports: overhead per minute of sim time, export time and size.

Run: ``.venv/bin/python bench/export.py [--out runs/bench_export] [--hz 20] [--figures docs/images]``.
Runs the scripted expert on robosuite lift and stack (inits 0-4 each: 10 episodes) twice, without and
with ``--record-steps HZ``, and prints per episode and in total: wall time of both runs, the sim time
the robot executed, the recording's wall and disk cost per minute of sim time; then the time and size
of ``waa export lerobot`` over the 10 recorded episodes and of ``waa export rerun`` for one.
``--figures`` also writes the README's pictures (frames decoded from the dataset's videos; Canvas strip).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import waa  # noqa: F401  (first: it sets one BLAS thread, as the `waa` command runs, before numpy loads BLAS)

# isort: split
import numpy as np

from waa.agents.pilot import make_pilot
from waa.episode.config import EpisodeConfig
from waa.episode.loop import run_task
from waa.export.lerobot import LeRobotExportConfig, export_lerobot
from waa.export.rerun_log import RerunExportConfig, export_rerun
from waa.traces.reader import EpisodeTrace
from waa.traces.steps import read_steps

#: Seconds spent inside the recorder (sampling + rendering) and the chunk writer (JPEG + npz + fsync).
SPENT = {"record": 0.0, "write": 0.0}


def _timed(cls: type, name: str, key: str) -> None:
    """Count the time spent in ``cls.name`` into ``SPENT[key]`` (a bench-only wrapper)."""
    inner = getattr(cls, name)

    def wrapper(*args, **kwargs):
        t = time.perf_counter()
        try:
            return inner(*args, **kwargs)
        finally:
            SPENT[key] += time.perf_counter() - t

    setattr(cls, name, wrapper)


EPISODES = [("robosuite/lift", i) for i in range(5)] + [("robosuite/stack", i) for i in range(5)]


def _du(folder: Path) -> int:
    return sum(p.stat().st_size for p in folder.rglob("*") if p.is_file())


def _run(task: str, init: int, folder: Path, hz: float | None) -> tuple[float, bool]:
    cfg = EpisodeConfig.from_dict({"record_steps": {"hz": hz}})
    t = time.perf_counter()
    r = run_task(task, init, make_pilot("scripted"), folder, config=cfg)
    return time.perf_counter() - t, r.success


def bench_recording(out: Path, hz: float, episodes: list[tuple[str, int]]) -> list[Path]:
    print(f"recording at {hz:g} Hz (128 px agentview + wrist, JPEG q90), scripted expert, {len(episodes)} episodes")
    print(f"{'episode':<22} {'ok':>3} {'sim s':>6} {'wall off':>9} {'wall on':>8} {'steps/ MB':>9}")
    rows, recorded = [], []
    for task, init in episodes:
        name = f"{task.replace('/', '_')}_{init}"
        off, ok_off = _run(task, init, out / "off" / name, None)
        on, ok_on = _run(task, init, out / "on" / name, hz)
        folder = out / "on" / name
        sim_s = len(read_steps(EpisodeTrace.open(folder).files)) / hz if (folder / "steps").exists() else 0.0
        disk = _du(folder / "steps") if (folder / "steps").exists() else 0
        rows.append((off, on, sim_s, disk))
        recorded.append(folder)
        print(f"{name:<22} {'y' if ok_on else 'n':>3} {sim_s:6.1f} {off:9.1f} {on:8.1f} {disk / 1e6:9.2f}")
        assert ok_on == ok_off, f"{name}: recording changed the outcome"
    off, on, sim, disk = (np.array(c) for c in zip(*rows, strict=True))
    sim_min = sim.sum() / 60
    print(
        f"total: {sim.sum():.1f} s of sim time executed; wall {off.sum():.1f} s without, {on.sum():.1f} s with "
        f"recording (+{(on.sum() - off.sum()) / len(rows):.1f} s per episode)"
    )
    print(
        f"recording overhead per minute of sim time: {(on.sum() - off.sum()) / sim_min:.1f} s wall, "
        f"{disk.sum() / 1e6 / sim_min:.1f} MB disk"
    )
    own = SPENT["record"] + SPENT["write"]
    print(
        f"time inside the recorder: {SPENT['record']:.1f} s sampling+rendering, {SPENT['write']:.1f} s writing "
        f"= {own / sim_min:.1f} s per minute of sim time ({own / sim.sum() * 1e3 / hz:.1f} ms per sample)"
    )
    return recorded


def bench_exports(out: Path, recorded: list[Path], figures: Path | None) -> None:
    t = time.perf_counter()
    s = export_lerobot(LeRobotExportConfig(runs=[str(p) for p in recorded], out=str(out / "lerobot"), overwrite=True))
    dt = time.perf_counter() - t
    print(
        f"waa export lerobot: {s.episodes} episodes, {s.frames} frames at {s.fps} fps in {dt:.1f} s "
        f"({s.frames / dt:.0f} frames/s); dataset {s.bytes / 1e6:.2f} MB ({s.bytes / s.frames / 1e3:.1f} kB/frame)"
    )
    for sim in (False, True):
        t = time.perf_counter()
        r = export_rerun(RerunExportConfig(run=str(recorded[0]), out=str(out / f"lift_sim{int(sim)}.rrd"), sim=sim))
        what = "with recomputed point clouds" if sim else "--no-sim"
        print(
            f"waa export rerun ({what}): {r.turns} turns, {r.samples} samples in {time.perf_counter() - t:.1f} s, "
            f"{r.bytes / 1e6:.2f} MB"
        )
    if figures is not None:
        _figures(out / "lerobot", recorded[0], figures)


def _figures(dataset: Path, episode: Path, figures: Path) -> None:
    """A strip of frames decoded from the dataset's two videos, and a strip of one episode's Canvases."""
    import av
    from PIL import Image

    figures.mkdir(parents=True, exist_ok=True)
    rows = []
    for key in ("agentview", "wrist"):
        with av.open(str(dataset / f"videos/observation.images.{key}/chunk-000/file-000.mp4")) as f:
            frames = [fr.to_ndarray(format="rgb24") for fr in f.decode(video=0)]
        n = len(read_steps(EpisodeTrace.open(episode).files))
        rows.append(np.concatenate([frames[i] for i in np.linspace(0, n - 1, 6).round().astype(int)], axis=1))
    Image.fromarray(np.concatenate(rows, axis=0)).save(figures / "export_lerobot_frames.png", optimize=True)
    trace = EpisodeTrace.open(episode)
    canvases = [trace.load_canvas(t) for t in trace.turns[::2]]
    h = 300
    canvases = [c.resize((int(c.width * h / c.height), h)) for c in canvases if c is not None]
    strip = Image.new("RGB", (sum(c.width for c in canvases), h), "white")
    x = 0
    for c in canvases:
        strip.paste(c, (x, 0))
        x += c.width
    strip.save(figures / "export_rerun_canvas_strip.png", optimize=True)
    print(f"figures: {figures}/export_lerobot_frames.png, {figures}/export_rerun_canvas_strip.png")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="runs/bench_export", help="working folder (episodes, dataset, recordings)")
    p.add_argument("--hz", type=float, default=20.0, help="recording rate")
    p.add_argument("--figures", help="also write the README pictures into this folder")
    p.add_argument("--smoke", action="store_true", help="one lift episode: a check that it runs")
    args = p.parse_args()
    from waa.traces.steps import StepsWriter
    from waa.world.step_recorder import StepRecorder

    _timed(StepRecorder, "__call__", "record")
    _timed(StepsWriter, "write", "write")
    out = Path(args.out)
    recorded = bench_recording(out, args.hz, EPISODES[:1] if args.smoke else EPISODES)
    bench_exports(out, recorded, Path(args.figures) if args.figures else None)


if __name__ == "__main__":
    main()
