"""Benchmark of the motion room on real LIBERO-Pro and robosuite scenes.

For each scene a fixed set of reachable targets is generated deterministically:
random arm configurations around the init configuration (seeded), kept when they are
collision-free, within the joint limits and put the TCP at least 5 cm above the
table; their FK TCP poses are the targets (so every target is reachable by
construction). Every target is proposed from the init state (IK + plan + report);
the first ``--execute`` feasible ones are executed (the state is restored between
runs) and their paths re-checked at a finer resolution afterwards. A second, smaller
set per scene (``--blocked``) keeps only targets whose straight joint-space line from
the start collides, so RRTConnect has to plan around something.

Usage: ``python bench/motion.py [--targets 50] [--execute 20] [--blocked 10] [--scenes ...] [--smoke]``
(``--smoke``: robosuite/lift, 3 targets, 1 executed, 1 blocked: a check that it runs).
"""

from __future__ import annotations

import argparse
import time

import waa  # noqa: F401  (first: it sets one BLAS thread, as the `waa` command runs, before numpy loads BLAS)

# isort: split
import numpy as np

from waa.motion import MotionBackend
from waa.motion.collision import CollisionChecker
from waa.world import make_world

DEFAULT_SCENES = ("robosuite/lift", "libero_pro/spatial_swap/0", "libero_pro/goal_task/3")


def reachable_targets(
    motion: MotionBackend, n: int, seed: int = 0, blocked: bool = False
) -> list[tuple[np.ndarray, np.ndarray]]:
    """``n`` (position, quat_xyzw) TCP targets from valid random configurations near the start;
    with ``blocked`` only those whose straight joint line from the start collides."""
    from scipy.spatial.transform import Rotation

    r = motion.rehearsal
    scene = r.sync(False)
    q0 = scene.q_current
    checker = CollisionChecker(scene)
    table_z = float(motion.world.workspace_center()[2])
    lo, hi = scene.joint_limits[:, 0] + 0.05, scene.joint_limits[:, 1] - 0.05
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        q = np.clip(q0 + rng.normal(0.0, 1.0 if blocked else 0.6, 7), lo, hi)
        p, R = scene.tcp_pose(q)
        if p[2] < table_z + 0.05 or not checker(q):
            continue
        if blocked and checker.first_invalid(np.stack([q0, q]), 0.005) is None:
            continue
        out.append((p, Rotation.from_matrix(R).as_quat()))
    scene.set_arm(q0)
    return out


def bench_scene(task: str, n_targets: int, n_execute: int, blocked: bool = False) -> dict:
    world = make_world(task, 0)
    try:
        motion = MotionBackend(world)
        targets = reachable_targets(motion, n_targets, blocked=blocked)
        snapshot = world.get_state()
        motion.propose(targets[0][0], targets[0][1])  # builds the planning copy once (not timed)
        ik_t, plan_t, total_t, wall_t, methods = [], [], [], [], {}
        ok = 0
        feasible = []
        failures: list[str] = []
        for p, q in targets:
            t0 = time.perf_counter()
            prop = motion.propose(p, q)
            wall_t.append(time.perf_counter() - t0)
            ik_t.append(prop.timings.get("ik", np.nan))
            plan_t.append(prop.timings.get("plan", np.nan))
            total_t.append(prop.timings["total"])
            if prop.ok:
                ok += 1
                feasible.append(prop)
                seg = prop.plan.segments[0]
                methods[seg] = methods.get(seg, 0) + 1
            else:
                methods[prop.feasibility.reason.value] = methods.get(prop.feasibility.reason.value, 0) + 1
                failures.append(f"{prop.feasibility.reason.value}: {prop.feasibility.message}")
        executed = reached = unplanned = grazing = refused = 0
        pos_err, ang_err = [], []
        fine = CollisionChecker(motion.rehearsal.scene, (), motion.rehearsal.scene.q_current)
        for prop in feasible[:n_execute]:
            world.set_state(snapshot)
            if not prop.plan.dense_checked:
                refused += 1
                continue
            if fine.first_invalid(prop.plan.path, 0.002) is not None:
                grazing += 1
            rep = motion.execute(prop)
            executed += 1
            reached += rep.reached
            unplanned += bool(rep.unplanned_contacts)
            pos_err.append(rep.position_error)
            ang_err.append(rep.angle_error_deg)
        world.set_state(snapshot)
        return {
            "task": task + (" [blocked]" if blocked else ""),
            "targets": len(targets),
            "ok": ok,
            "ik": np.array(ik_t),
            "plan": np.array(plan_t),
            "total": np.array(total_t),
            "wall": np.array(wall_t),
            "methods": methods,
            "failures": failures,
            "executed": executed,
            "reached": reached,
            "unplanned": unplanned,
            "grazing": grazing,
            "refused": refused,
            "pos_err": np.array(pos_err),
            "ang_err": np.array(ang_err),
        }
    finally:
        world.close()


def _ms(a: np.ndarray) -> str:
    a = a[np.isfinite(a)]
    return f"{np.median(a) * 1e3:7.1f} / {np.percentile(a, 90) * 1e3:7.1f}" if a.size else "    n/a"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--targets", type=int, default=50)
    ap.add_argument("--execute", type=int, default=20)
    ap.add_argument("--blocked", type=int, default=10, help="extra targets per scene whose straight line collides")
    ap.add_argument("--scenes", nargs="*", default=list(DEFAULT_SCENES))
    ap.add_argument("--smoke", action="store_true", help="lift, 3 targets, 1 executed, 1 blocked (overrides those)")
    args = ap.parse_args()
    if args.smoke:
        args.scenes, args.targets, args.execute, args.blocked = ["robosuite/lift"], 3, 1, 1
    rows = [bench_scene(t, args.targets, args.execute) for t in args.scenes]
    hard = [bench_scene(t, args.blocked, args.blocked, blocked=True) for t in args.scenes if args.blocked > 0]
    print("\ntimes in ms, median / p90; 'proposal' = IK + plan + timing + report (wall clock)")
    print("exec reached: executed plans ending within 5 mm / 2 deg; unplanned: executions touching anything")
    print("not allowed by the plan; refused: plans without the dense re-check; graze@2mrad: executed paths")
    print("that a finer re-check (0.002 rad, clearance included) flags\n")
    head = f"{'scene':38s} {'IK':>17s} {'plan':>17s} {'proposal':>17s} {'success':>9s} {'exec reached':>13s}"
    print(head + f" {'unplanned':>9s} {'refused':>7s} {'graze@2mrad':>11s}  errors (median mm / deg)")
    for r in rows + [_merge(rows)] + hard + ([_merge(hard, "ALL [blocked]")] if hard else []):
        succ = f"{r['ok']}/{r['targets']}"
        ex = f"{r['reached']}/{r['executed']}"
        err = f"{np.median(r['pos_err']) * 1e3:.1f} / {np.median(r['ang_err']):.2f}" if r["pos_err"].size else "n/a"
        print(
            f"{r['task']:38s} {_ms(r['ik']):>17s} {_ms(r['plan']):>17s} {_ms(r['wall']):>17s} {succ:>9s} "
            f"{ex:>13s} {r['unplanned']:>9d} {r['refused']:>7d} {r['grazing']:>11d}  {err}"
        )
    for r in rows + hard:
        print(f"  {r['task']}: outcomes {r['methods']}")
        for f in r["failures"]:
            print(f"    failed: {f}")


def _merge(rows: list[dict], name: str = "ALL") -> dict:
    out: dict = {"task": name, "methods": {}}
    for k in ("ik", "plan", "total", "wall", "pos_err", "ang_err"):
        out[k] = np.concatenate([r[k] for r in rows])
    for k in ("targets", "ok", "executed", "reached", "unplanned", "grazing", "refused"):
        out[k] = sum(r[k] for r in rows)
    return out


if __name__ == "__main__":
    main()
