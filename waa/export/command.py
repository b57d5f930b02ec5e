"""``waa export lerobot`` and ``waa export rerun`` (registered into :mod:`waa.cli`)."""

from __future__ import annotations

import argparse
import sys

from waa.commands import command
from waa.config_flags import IntArg, PathArg


def _fail(name: str, exc: Exception) -> int:
    print(f"waa export {name}: error: {exc}", file=sys.stderr)
    return 2


def _export_args(p: argparse.ArgumentParser) -> None:
    sub = p.add_subparsers(dest="export_format", required=True)
    le = sub.add_parser("lerobot", help="episodes recorded with --record-steps -> a LeRobotDataset (v3.0)")
    le.add_argument(
        "runs", nargs="+", metavar="RUN_DIR", type=PathArg("dir"), help="episode folders, or folders holding them"
    )
    le.add_argument("--out", required=True, type=PathArg("dir", output=True), help="dataset folder")
    le.add_argument(
        "--fps", type=IntArg(1, 1000), help="frames per second (default: the recorded rate; must divide it)"
    )
    le.add_argument(
        "--only-success", action="store_true", help="keep only the episodes the benchmark judged successful"
    )
    le.add_argument("--vcodec", default="libsvtav1", choices=("libsvtav1", "h264"), help="video codec (default AV1)")
    le.add_argument("--overwrite", action="store_true", help="replace a non-empty --out folder")
    rr = sub.add_parser("rerun", help="one episode -> a Rerun recording (.rrd)")
    rr.add_argument("run", metavar="RUN_DIR", type=PathArg("dir"), help="the episode folder")
    rr.add_argument("--out", required=True, type=PathArg("file", output=True), help="the .rrd file")
    rr.add_argument("--no-sim", action="store_true", help="do not rebuild the scene (no point clouds, no turn TCP)")
    rr.add_argument(
        "--point-size", type=IntArg(16, 1024), default=128, help="edge of the cameras fused into point clouds, px"
    )


@command("export", _export_args)
def _export(args: argparse.Namespace) -> int:
    """The field's formats: `waa export lerobot` (a LeRobotDataset), `waa export rerun` (a .rrd recording)."""
    from waa.export.errors import ExportError

    name = args.export_format
    try:
        if name == "lerobot":
            return _lerobot(args)
        return _rerun(args)
    except ExportError as exc:
        return _fail(name, exc)


def _lerobot(args: argparse.Namespace) -> int:
    from waa.export.lerobot import LeRobotExportConfig, export_lerobot
    from waa.export.lerobot_video import VideoConfig

    cfg = LeRobotExportConfig(
        runs=args.runs,
        out=args.out,
        fps=args.fps,
        only_success=args.only_success,
        overwrite=args.overwrite,
        video=VideoConfig(codec=args.vcodec),
    )
    s = export_lerobot(cfg)
    for line in s.skipped:
        print(f"skipped {line}", file=sys.stderr)
    print(
        f"{s.out}: {s.episodes} episodes, {s.frames} frames at {s.fps} fps, {s.bytes / 1e6:.2f} MB "
        f"({len(s.skipped)} skipped); LeRobotDataset v3.0"
    )
    return 0


def _rerun(args: argparse.Namespace) -> int:
    from waa.export.rerun_log import RerunExportConfig, export_rerun

    s = export_rerun(RerunExportConfig(run=args.run, out=args.out, sim=not args.no_sim, point_size=args.point_size))
    size = s.bytes / 1e6
    print(f"{s.out}: {s.turns} turns, {s.samples} control-rate samples, {len(s.entities)} entities, {size:.2f} MB")
    return 0
