"""Benchmark of ``propose_grasps`` on real scenes (sim grounding on LIBERO-Pro and robosuite).

Run: ``.venv/bin/python bench/grasps.py [--repeats N] [--cache PATH] [--rebuild] [--smoke]``.

Regions are built once with the ``sim`` grounding backend (agentview 256², the default extra
viewpoints) for the objects and parts of several tasks, and saved as plain arrays in an ``.npz``
(``--cache``, default ``<project cache>/bench/grasp_regions.npz``; rebuilt when the scene list
changes or with ``--rebuild``), so only ``propose_grasps(region)`` is timed. Each region is
timed ``--repeats`` times after one warm-up call; a line per region gives its point counts, the
median time and the best seed (or why there is none). The last line is
``propose_grasps ms: median M | p90 P``, over the regions' median times.

``--smoke`` builds a single region of ``robosuite/lift`` (no cache) and times it once: a check
that the script still runs.

The timed code is whatever ``waa`` is imported: run with ``PYTHONPATH=<checkout>`` to time
another tree against the same cached regions.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np

import waa  # noqa: F401  (environment first)
from waa._runtime import project_cache_dir
from waa.perception.grasps.propose import NoGraspError, propose_grasps
from waa.perception.grounding.types import Region
from waa.world.camera import Camera

# Things a pilot would grasp in each scene (objects and fixture parts; goal sites are left out:
# they are refused before any candidate is made).
SCENES = {
    "robosuite/lift": ["red cube"],
    "robosuite/stack": ["red cube", "green cube"],
    "libero_pro/spatial_task/0": ["akita black bowl", "plate", "ramekin", "cookie box"],
    "libero_pro/spatial_swap/4": ["akita black bowl", "top drawer", "plate"],
    "libero_pro/object_task/0": ["cream cheese", "basket", "milk"],
    "libero_pro/object_swap/4": ["ketchup", "basket"],
    "libero_pro/goal_task/0": ["bottom drawer handle", "top drawer handle", "stove knob", "wine bottle", "black bowl"],
    "libero_pro/goal_swap/5": ["plate", "rack"],
}
SMOKE = {"robosuite/lift": ["red cube"]}


def build_regions(scenes: dict[str, list[str]]) -> list[tuple[str, Region]]:
    """``(task, region)`` for every query that grounds (printing those that do not)."""
    from waa.perception.grounding.base import GroundingError, make_grounding
    from waa.world import make_world

    grounding = make_grounding("sim")
    out = []
    for task, queries in scenes.items():
        world = make_world(task, 0)
        view = world.camera("agentview", 256, 256)
        for q in queries:
            try:
                out.append((task, grounding.detect_region(world, q, view)))
            except GroundingError as exc:
                print(f"{task:28} {q:22} not grounded: {exc}")
        world.close()
        print(f"built regions of {task}", flush=True)
    return out


def save_regions(path: Path, scenes: dict[str, list[str]], regions: list[tuple[str, Region]]) -> None:
    """Points, context and names of each region (no pickled objects)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    meta = {"scenes": scenes, "regions": [[t, r.query, r.label, r.kind] for t, r in regions]}
    arrays = {f"points_{i}": r.points for i, (_, r) in enumerate(regions)}
    arrays |= {f"context_{i}": r.context for i, (_, r) in enumerate(regions)}
    np.savez_compressed(path, meta=np.array(json.dumps(meta)), **arrays)


def load_regions(path: Path, scenes: dict[str, list[str]]) -> list[tuple[str, Region]] | None:
    """The cached regions, or ``None`` when there is no cache or it holds other scenes."""
    if not path.is_file():
        return None
    with np.load(path, allow_pickle=False) as z:
        meta = json.loads(str(z["meta"]))
        if meta["scenes"] != scenes:
            return None
        view = Camera.look_at("cached", [1.0, 0.0, 1.0], [0.5, 0.0, 0.0], 8, 8, 50)  # unused by the sampler
        out = []
        for i, (task, query, label, kind) in enumerate(meta["regions"]):
            pts = z[f"points_{i}"]
            region = Region(
                query, label, kind, pts, pts.mean(axis=0), view, np.zeros((8, 8), bool), None, z[f"context_{i}"]
            )
            out.append((task, region))
    return out


def time_region(region: Region, repeats: int) -> tuple[float, str]:
    """Median seconds of ``propose_grasps(region)`` and its best seed (or why none)."""
    times, best = [], ""
    for k in range(repeats + 1):
        t = time.perf_counter()
        try:
            seeds = propose_grasps(region)
            best = f"{len(seeds)}: {seeds[0].description}"
        except NoGraspError as exc:
            best = "none: " + str(exc).split("(")[1].split(")")[0]
        if k:  # the first call is a warm-up (imports, caches)
            times.append(time.perf_counter() - t)
    return statistics.median(times), best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--cache", type=Path, default=project_cache_dir() / "bench" / "grasp_regions.npz")
    ap.add_argument("--rebuild", action="store_true", help="ground the regions again even if cached")
    ap.add_argument("--smoke", action="store_true", help="one region, one timed call, no cache")
    args = ap.parse_args()
    if args.smoke:
        regions, repeats = build_regions(SMOKE), 1
    else:
        regions, repeats = None if args.rebuild else load_regions(args.cache, SCENES), args.repeats
        if regions is None:
            regions = build_regions(SCENES)
            save_regions(args.cache, SCENES, regions)
            print(f"regions saved to {args.cache}")
    header = f"{'task':28} {'region':42} {'points':>6} {'context':>7} {'ms':>7}  best seed"
    print(header)
    print("-" * len(header))
    medians = []
    for task, region in regions:
        t, best = time_region(region, repeats)
        medians.append(1e3 * t)
        print(f"{task:28} {region.label:42} {len(region.points):6d} {len(region.context):7d} {1e3 * t:7.1f}  {best}")
    print("-" * len(header))
    p90 = float(np.percentile(medians, 90))
    print(f"propose_grasps ms: median {statistics.median(medians):.1f} | p90 {p90:.1f}")


if __name__ == "__main__":
    main()
