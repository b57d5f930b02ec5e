"""Benchmark of sim grounding and grasp proposals on one scene per LIBERO-Pro split and robosuite.

Run: ``.venv/bin/python bench/grounding.py [--repeats N] [--smoke]``. For every query of a scene it
prints what it resolved to, the median time of ``detect_region`` (given view only, and with
the default 4 extra viewpoints), of ``locate_point`` and of ``propose_grasps``, and the
number of grasp seeds with the best one (or why there is none). ``--smoke`` runs the lift
scene's one query once: a check that the script runs.
"""

from __future__ import annotations

import argparse
import statistics
import time

import waa  # noqa: F401  (environment first)
from waa.perception.grasps.propose import NoGraspError, propose_grasps
from waa.perception.grounding.base import GroundingError, make_grounding
from waa.perception.grounding.sim import SimGroundingConfig
from waa.world import make_world

# Queries a pilot would ask for each scene's instruction (the objects, fixtures and places).
SCENES = {
    "robosuite/lift": ["red cube"],
    "robosuite/stack": ["red cube", "green cube"],
    "robosuite/restack": ["green cube", "red cube"],
    "libero_pro/spatial_task/0": ["akita black bowl", "plate", "ramekin", "cookie box"],
    "libero_pro/spatial_swap/4": ["akita black bowl", "top drawer", "plate"],
    "libero_pro/object_task/0": ["cream cheese", "basket", "inside the basket", "milk"],
    "libero_pro/object_swap/4": ["ketchup", "basket"],
    "libero_pro/goal_task/0": ["bottom drawer handle", "top drawer handle", "stove knob", "wine bottle"],
    "libero_pro/goal_swap/5": ["plate", "front of the stove", "top of the cabinet", "rack"],
}


def median_time(fn, repeats: int) -> tuple[float, object]:
    out, times = None, []
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--smoke", action="store_true", help="robosuite/lift's query only, once (overrides --repeats)")
    args = ap.parse_args()
    scenes = {"robosuite/lift": SCENES["robosuite/lift"]} if args.smoke else SCENES
    if args.smoke:
        args.repeats = 1
    fast = make_grounding("sim", SimGroundingConfig(extra_views=0))
    full = make_grounding("sim")
    header = f"{'task':28} {'query':22} {'resolved to':40} {'1 view':>7} {'5 views':>7} {'point':>6} {'grasp':>6} seeds"
    print(header)
    print("-" * len(header))
    totals: dict[str, list[float]] = {"1 view": [], "5 views": [], "point": [], "grasp": []}
    for task, queries in scenes.items():
        world = make_world(task, 0)
        view = world.camera("agentview", 256, 256)
        full.detect_region(world, queries[0], view)  # first render per image size builds a GL context
        for q in queries:
            try:
                t1, _ = median_time(lambda q=q, w=world, v=view: fast.detect_region(w, q, v), args.repeats)
                t5, region = median_time(lambda q=q, w=world, v=view: full.detect_region(w, q, v), args.repeats)
                tp, _ = median_time(lambda q=q, w=world, v=view: full.locate_point(w, q, v, force_refresh=True), 1)
            except GroundingError as exc:
                print(f"{task:28} {q:22} ERROR {exc}")
                continue
            tg, seeds = median_time(lambda r=region: _grasps(r), args.repeats)
            for k, v in zip(totals, (t1, t5, tp, tg), strict=True):
                totals[k].append(v)
            best = seeds if isinstance(seeds, str) else f"{len(seeds)}: {seeds[0].description}"
            print(
                f"{task:28} {q:22} {region.label:40} {t1 * 1e3:6.0f}ms {t5 * 1e3:6.0f}ms "
                f"{tp * 1e3:5.0f}ms {tg * 1e3:5.0f}ms {best}"
            )
        world.close()
    print("-" * len(header))
    medians = ", ".join(f"{k} {statistics.median(v) * 1e3:.0f} ms" for k, v in totals.items())
    print(f"medians over all queries: {medians}")


def _grasps(region):
    try:
        return propose_grasps(region)
    except NoGraspError as exc:
        return "none: " + str(exc).split("(")[1].split(")")[0]


if __name__ == "__main__":
    main()
