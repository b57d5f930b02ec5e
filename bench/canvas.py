"""Benchmark of the visual action workspace: time per Canvas and how readable the Contact views are.

Run: ``.venv/bin/python bench/canvas.py [--repeats N] [--tasks ...] [--panel-size PX] [--save DIR] [--json FILE]
[--smoke]`` (``--json``: the per-source summary as data as well).
(``--smoke``: robosuite/lift only, one timed turn, 128 px panels: a check that it runs).

Timing. For every task and point-cloud source it builds the world, runs one untimed
warm-up turn (one-time setup: EGL contexts, robot surface sampling, the sim source's
static scene), then times ``--repeats`` turns in which the arm has moved a little, each
with a ghost preview, and prints medians in milliseconds. Rows: ``sim`` (only the robot
moved), ``sim*`` (an object moved 1 cm as well each turn: the Canvas right after objects
moved), ``rgbd`` (every rig camera rendered every turn).

Readability, per Contact panel (without overlays), against the simulator's own render
of the same camera (depth + geom segmentation, used here only to measure):

* holes: the share of pixels inside the robot's and the objects' true silhouettes
  (eroded by 2 px, so anti-aliased rims do not count) where the panel shows nothing, or
  a surface more than 1.5 cm behind the true one (seen through a gap). Rims are 2 px at the
  reference 320 px panels and as wide in the picture above (6 px at 1024: a splat's edge, like the
  splat, is three times wider there); the figures with 2 px rims are printed too;
* seen holes (``rgbd`` only): the same share counted only over the object pixels whose true
  surface point some rig camera measured (a rig frame's pixel, after the self-filter, lifts to
  within 5 mm of it; 2 px off the unseen part, as the silhouettes are eroded): the rest no rig
  camera sees, so no renderer could show it from there;
* contrast: mean luminance difference (0-255) between the robot's rim inside its
  silhouette and the scene surface in the 3 px band just outside it (how well the robot
  stands out from what lies behind it, e.g. a white table).

The arm is first lowered (kinematically, to a planned IK goal) so that the fingertips
are a few centimetres above the table: the Contact views then show the gripper against
the table, the situation a pilot has to read before a grasp.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from pathlib import Path

import waa  # noqa: F401  (first: it sets one BLAS thread, as the `waa` command runs, before numpy loads BLAS)

# isort: split
import numpy as np

from waa.perception.sources.base import make_source
from waa.workspace.builder import CONTACT_PANELS, REFERENCE_PANEL, Overlays, VisualWorkspace, WorkspaceConfig
from waa.workspace.ghost import GhostSpec
from waa.world import make_world
from waa.world.privileged import SimOracle

TASKS = ["robosuite/stack", "libero_pro/spatial_swap/0", "libero_pro/goal_task/3"]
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


def nudge_object(world, k: int) -> None:
    """Move the first movable object 1 cm sideways (privileged: the bench's own change of scene)."""
    oracle = SimOracle(world)
    name = oracle.object_names()[0]
    pos, quat = oracle.object_pose(name)
    oracle.set_object_pose(name, pos + [0.0, 0.01 if k % 2 else -0.01, 0.0], quat)


def nudge_arm(world, rng: np.random.Generator, q0: np.ndarray) -> None:
    """Put the arm a few degrees away from ``q0`` (kinematics only; the bench's own turn change)."""
    import mujoco  # after waa has chosen the GL backend

    world.data.qpos[world.arm_qpos_adr] = q0 + rng.uniform(-0.03, 0.03, size=7)
    mujoco.mj_forward(world.model, world.data)


def _luma(rgb: np.ndarray) -> np.ndarray:
    return rgb[..., :3].astype(np.float64) @ [0.299, 0.587, 0.114]


def rig_tree(frames):
    """A KD-tree over every rig frame's lifted pixels (what the rig measured, after the self-filter)."""
    from scipy.spatial import cKDTree

    return cKDTree(np.concatenate([f.camera.unproject_depth(f.depth)[0] for f in frames]))


def seen_by_rig(camera, true_depth: np.ndarray, pixels: np.ndarray, measured, tol: float = 0.005) -> np.ndarray:
    """Which of ``pixels`` (boolean mask over ``camera``'s image) show a true surface point that the
    rig measured: one of the lifted rig pixels in ``measured`` (:func:`rig_tree`) lies within ``tol`` (m)."""
    rows, cols = np.nonzero(pixels)
    pts = camera.unproject(np.column_stack([cols + 0.5, rows + 0.5]), true_depth[rows, cols])
    dist, _ = measured.query(pts, distance_upper_bound=tol)
    out = np.zeros_like(pixels)
    out[rows, cols] = np.isfinite(dist)
    return out


def readability(world, canvas, frames=None, rim: int = 2) -> dict[str, tuple[int, int, list[float]]]:
    """Hole pixels / silhouette pixels for robot and objects, and the robot's rim contrast, per Contact
    panel; with the rig's ``frames`` also ``seen``: holes / pixels over the object surface the rig saw.
    ``rim``: the silhouettes' rims left out (px; 2 at the reference panel size, grown with the panel)."""
    from scipy.ndimage import binary_dilation, binary_erosion

    oracle = SimOracle(world)
    objects = set(oracle.object_names())
    is_object = np.array([lab in objects for lab in world.geom_labels])
    robot_geom = np.asarray(world.robot_geom, bool)
    out: dict[str, tuple[int, int, list[float]]] = {"robot": (0, 0, []), "object": (0, 0, []), "seen": (0, 0, [])}
    measured = None if frames is None else rig_tree(frames)  # the same for both panels
    band = round(1.5 * rim)  # the scene band outside the robot the contrast compares with (3 px at rim 2)
    for name in CONTACT_PANELS:
        p = canvas.panel(name)
        true_depth, geoms = oracle.depth_and_geoms(p.camera)
        hit = geoms >= 0
        shown = np.isfinite(p.depth) & (p.depth < true_depth + 0.015)
        for kind, mask in (("robot", robot_geom), ("object", is_object)):
            sil = binary_erosion(hit & mask[np.where(hit, geoms, 0)], iterations=rim)
            holes, total, contrast = out[kind]
            out[kind] = (holes + int((sil & ~shown).sum()), total + int(sil.sum()), contrast)
            if kind == "object" and measured is not None:
                # off the unseen part by the rim, as the silhouettes are eroded: the rim of what the rig saw is
                # not a hole either (the silhouette's own rim is off already)
                unseen = sil & ~seen_by_rig(p.camera, true_depth, sil, measured)
                sil = sil & ~binary_dilation(unseen, iterations=rim)
                holes, total, _ = out["seen"]
                out["seen"] = (holes + int((sil & ~shown).sum()), total + int(sil.sum()), [])
        robot = p.label == 1
        inner = robot & ~binary_erosion(robot, iterations=rim)
        outer = binary_dilation(robot, iterations=band) & ~robot & np.isfinite(p.depth)  # scene behind, not void
        if inner.sum() > 20 and outer.sum() > 20:
            lum = _luma(p.rgb)
            out["robot"][2].append(abs(float(lum[inner].mean() - lum[outer].mean())))
    return out


def rim_px(panel_size: int) -> int:
    """The silhouette rim the readability figures leave out: 2 px at the reference panel size and below,
    as wide in the picture above it (splats, and so the uncertainty of an edge, grow with the panel)."""
    return round(2 * max(1.0, panel_size / REFERENCE_PANEL))


def lower_arm(world, height: float = 0.05) -> np.ndarray:
    """Put the arm (kinematics only) where the TCP is ``height`` above the table; returns the arm angles."""
    import mujoco

    from waa.motion import MotionBackend

    tcp = world.robot_state().tcp_position
    target = np.array([tcp[0], tcp[1], world.workspace_center()[2] + height])
    p = MotionBackend(world).propose(target)
    if p.q_goal is not None:
        world.data.qpos[world.arm_qpos_adr] = p.q_goal
        mujoco.mj_forward(world.model, world.data)
    return world.data.qpos[world.arm_qpos_adr].copy()


def bench_task(task: str, repeats: int, config: WorkspaceConfig, save: Path | None) -> list[dict]:
    world = make_world(task, 0)
    rows = []
    try:
        q0 = lower_arm(world)
        ghost = GhostSpec(tuple(float(v) for v in q0 + [0.25, 0.3, 0.0, -0.3, 0.0, 0.2, 0.3]), label="bench")
        for label, source, moved in (("sim", "sim", False), ("sim*", "sim", True), ("rgbd", "rgbd", False)):
            ws = VisualWorkspace(make_source(source), config)
            rng = np.random.default_rng(0)
            t = time.perf_counter()
            ws.build_canvas(world, overlays=Overlays(ghost=ghost))
            setup = time.perf_counter() - t
            samples: dict[str, list[float]] = {k: [] for k, _ in COLUMNS}
            samples["cpu"] = []
            for k in range(repeats):
                nudge_arm(world, rng, q0)
                if moved:
                    nudge_object(world, k)
                c0 = time.process_time()
                ws.build_canvas(world, overlays=Overlays(ghost=ghost))
                samples["cpu"].append(time.process_time() - c0)
                for k, _ in COLUMNS:
                    samples[k].append(ws.timings.get(k, 0.0))
            row = {"task": task, "source": label, "first turn": setup}
            row.update({k: statistics.median(v) for k, v in samples.items()})
            if not moved:
                plain = ws.build_canvas(world)
                frames = list(ws.last_capture.frames.values()) if source == "rgbd" else None
                row["read"] = readability(world, plain, frames, rim_px(config.panel_size))
                if rim_px(config.panel_size) != 2:  # the fixed 2 px rims as well, for comparison
                    row["read2"] = readability(world, plain, frames, 2)
                if save is not None:
                    stem = f"{task.replace('/', '_')}_{source}"
                    plain.save(save / f"{stem}.png", with_calibration=False)
                    ws.build_canvas(world, overlays=Overlays(ghost=ghost)).save(
                        save / f"{stem}_ghost.png", with_calibration=False
                    )
            ws.close()
            rows.append(row)
        nudge_arm(world, np.random.default_rng(0), q0)
    finally:
        world.close()
    return rows


def _pct(holes: int, total: int) -> str:
    return f"{100.0 * holes / total:.1f}" if total else "-"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--tasks", nargs="*", default=TASKS)
    ap.add_argument("--panel-size", type=int, default=None, help="panel edge (px); default: WorkspaceConfig's")
    ap.add_argument("--save", help="write each task's Canvas (plain and with a ghost) into this folder")
    ap.add_argument("--smoke", action="store_true", help="lift only, 1 turn, 128 px panels (overrides the sizes)")
    ap.add_argument("--json", help="also write the per-source summary (the last lines' figures) to this JSON file")
    args = ap.parse_args()
    if args.smoke:
        args.tasks, args.repeats, args.panel_size = ["robosuite/lift"], 1, 128
    config = WorkspaceConfig() if args.panel_size is None else WorkspaceConfig(panel_size=args.panel_size)
    save = Path(args.save) if args.save else None
    if save is not None:
        save.mkdir(parents=True, exist_ok=True)
    print(f"load average before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores (wall times grow with load)")
    rows = [r for task in args.tasks for r in bench_task(task, args.repeats, config, save)]
    head = ["task", "source", "first turn"] + [h for _, h in COLUMNS] + ["CPU ms"]
    print(f"median ms over {args.repeats} turns, panels {config.panel_size} px (first turn = setup + first capture)")
    print(" | ".join(f"{h:>10}" if i > 1 else f"{h:<26}"[: 26 if i == 0 else 6] for i, h in enumerate(head)))
    for r in rows:
        cells = [f"{r['task']:<26}", f"{r['source']:<6}", f"{r['first turn'] * 1e3:>10.0f}"]
        cells += [f"{r[k] * 1e3:>10.1f}" for k, _ in COLUMNS] + [f"{r['cpu'] * 1e3:>10.0f}"]
        print(" | ".join(cells))
    rim = rim_px(config.panel_size)
    print(
        "\nContact views: hole % inside silhouettes (robot, objects) and robot rim contrast (luminance, 0-255); "
        f"rims of {rim} px left out"
    )
    agg: dict[str, list[int]] = {}
    summary: dict[str, dict] = {}
    for r in rows:
        if "read" not in r:
            continue
        rd = r["read"]
        con = rd["robot"][2]
        seen = f" (seen by the rig {_pct(*rd['seen'][:2])} %)" if rd["seen"][1] else ""
        print(
            f"{r['task']:<26} {r['source']:<5} holes robot {_pct(*rd['robot'][:2])} %, objects "
            f"{_pct(*rd['object'][:2])} %{seen}, contrast {statistics.mean(con) if con else float('nan'):.0f}"
        )
        for k in ("robot", "object", "seen"):
            a = agg.setdefault(f"{r['source']}_{k}", [0, 0])
            a[0] += rd[k][0]
            a[1] += rd[k][1]
        agg.setdefault(f"{r['source']}_contrast", []).extend(int(round(c)) for c in con)
    for src in ("sim", "rgbd"):  # the same images measured with the reference size's 2 px rims
        fixed = [r["read2"] for r in rows if r["source"] == src and "read2" in r]
        if fixed:
            h = {k: [sum(f[k][0] for f in fixed), sum(f[k][1] for f in fixed)] for k in ("robot", "object", "seen")}
            seen = f" (seen by the rig {_pct(*h['seen'])} %)" if h["seen"][1] else ""
            con = [c for f in fixed for c in f["robot"][2]]
            summary.setdefault(src, {})["holes_2px_rims_pct"] = {k: _pct(*v) for k, v in h.items() if v[1]}
            print(
                f"{src:<5} with 2 px rims: holes robot {_pct(*h['robot'])} %, objects {_pct(*h['object'])} %{seen}; "
                f"robot contrast {statistics.mean(con) if con else float('nan'):.0f}"
            )
    for src in ("sim", "sim*", "rgbd"):
        tot = [r["total"] for r in rows if r["source"] == src]
        print(f"{src:<5} over tasks: Canvas median {statistics.median(tot) * 1e3:.0f} ms", end="")
        summary.setdefault(src, {})["canvas_median_ms"] = round(statistics.median(tot) * 1e3)
        if f"{src}_robot" in agg:
            hr, ho, con = agg[f"{src}_robot"], agg[f"{src}_object"], agg[f"{src}_contrast"]
            hs = agg[f"{src}_seen"]
            summary[src][f"holes_{rim}px_rims_pct"] = {"robot": _pct(*hr), "object": _pct(*ho)} | (
                {"seen": _pct(*hs)} if hs[1] else {}
            )
            summary[src]["robot_contrast"] = round(statistics.mean(con)) if con else None
            seen = f" (seen by the rig {_pct(*hs)} %)" if hs[1] else ""
            print(
                f"; holes robot {_pct(*hr)} %, objects {_pct(*ho)} %{seen}; "
                f"robot contrast {statistics.mean(con) if con else float('nan'):.0f}",
                end="",
            )
        print()
    if args.json:
        doc = {"panel_size": config.panel_size, "repeats": args.repeats, "tasks": args.tasks, "sources": summary}
        Path(args.json).write_text(json.dumps(doc, indent=1) + "\n")


if __name__ == "__main__":
    main()
