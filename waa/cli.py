"""The ``waa`` command. Each subcommand is a thin wrapper over a room's function."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

Command = Callable[[argparse.Namespace], int]
_COMMANDS: dict[str, tuple[Callable[[argparse.ArgumentParser], None], Command]] = {}


def command(name: str, add_args: Callable[[argparse.ArgumentParser], None]):
    """Register a subcommand: ``add_args`` declares its flags, the function runs it."""

    def deco(fn: Command) -> Command:
        _COMMANDS[name] = (add_args, fn)
        return fn

    return deco


def _tasks_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--suite", help="only this suite, e.g. libero_pro/spatial_swap, libero_pro, robosuite")


@command("tasks", _tasks_args)
def _tasks(args: argparse.Namespace) -> int:
    """List every registered task with its instruction."""
    from waa.world.registry import all_tasks

    tasks = all_tasks(args.suite)
    width = max(len(t.name) for t in tasks)
    for t in tasks:
        print(f"{t.name:<{width}}  {t.instruction}")
    print(f"{len(tasks)} tasks", file=sys.stderr)
    return 0


def _snapshot_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("task", help="registry name, e.g. libero_pro/spatial_swap/3 (see `waa tasks`)")
    p.add_argument("--init", type=int, default=0, help="init-state index (default 0)")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--size", type=int, default=256, help="image size in pixels (square)")
    p.add_argument("--cameras", nargs="*", help="scene cameras to render (default: all standard ones)")


@command("snapshot", _snapshot_args)
def _snapshot(args: argparse.Namespace) -> int:
    """Write a PNG per camera and the scene point cloud (PLY) of a task's init state."""
    from waa.world.snapshot import write_snapshot

    for p in write_snapshot(args.task, args.init, args.out, args.cameras, args.size):
        print(p)
    return 0


#: Parts of the episode document ``waa canvas`` does not use (it composes one Canvas, no episode).
_CANVAS_SKIP = ("out", "pilot", "models", "skills", "harness.grounding", "harness.finish_task", "harness.control")


def _canvas_args(p: argparse.ArgumentParser) -> None:
    from waa.episode.cli import add_episode_flags

    add_episode_flags(p, skip=_CANVAS_SKIP)
    p.add_argument("--out", dest="png", default="canvas.png", help="output PNG (a .json calibration goes beside it)")
    p.add_argument("--preview", action="store_true", help="draw a sample proposal's ghost")


@command("canvas", _canvas_args)
def _canvas(args: argparse.Namespace) -> int:
    """Write the Canvas (NOW, Contact Front/Side, wrist) of a task's init state."""
    from pathlib import Path

    from waa.config_codec import ConfigError
    from waa.episode.cli import episode_document
    from waa.episode.config import EpisodeConfig
    from waa.workspace.snapshot import write_canvas

    try:
        cfg = EpisodeConfig.from_dict(episode_document(args))
        if not cfg.task:
            raise ConfigError("name a task, e.g. robosuite/lift (see `waa tasks`)")
    except ConfigError as e:
        print(f"waa canvas: error: {e}", file=sys.stderr)
        return 2
    h = cfg.harness
    print(write_canvas(cfg.task, cfg.init, h.source, Path(args.png), args.preview, h.workspace))
    return 0


def _run_args(p: argparse.ArgumentParser) -> None:
    from waa.episode.cli import add_run_args

    add_run_args(p)


@command("run", _run_args)
def _run(args: argparse.Namespace) -> int:
    """Run one episode: a line per turn, the trace, an HTML report and the benchmark's verdict."""
    from waa.episode.cli import run_command

    return run_command(args)


def _eval_args(p: argparse.ArgumentParser) -> None:
    from waa.eval.command import add_eval_args

    add_eval_args(p)


@command("eval", _eval_args)
def _eval(args: argparse.Namespace) -> int:
    """Evaluate a pilot over suites: a fresh process per episode, resumable, paper-format tables."""
    from waa.eval.command import eval_command

    return eval_command(args)


def _report_args(p: argparse.ArgumentParser) -> None:
    from waa.eval.command import add_report_args

    add_report_args(p)


@command("report", _report_args)
def _report(args: argparse.Namespace) -> int:
    """Regenerate the tables, CSV, HTML index and chart of a `waa eval` results folder."""
    from waa.eval.command import report_command

    return report_command(args)


def _compare_args(p: argparse.ArgumentParser) -> None:
    from waa.eval.command import add_compare_args

    add_compare_args(p)


@command("compare", _compare_args)
def _compare(args: argparse.Namespace) -> int:
    """Two `waa eval` runs side by side, per split, with the differences."""
    from waa.eval.command import compare_command

    return compare_command(args)


import waa.export.command  # noqa: E402, F401  (registers `waa export`)
import waa.skills.cli  # noqa: E402, F401  (registers `waa skills`)
import waa.train.cli  # noqa: E402, F401  (registers `waa sft` and `waa train`)


def _gui_args(p: argparse.ArgumentParser) -> None:
    from waa.gui.command import add_gui_args

    add_gui_args(p)


@command("gui", _gui_args)
def _gui(args: argparse.Namespace) -> int:
    """Serve the Canvas-GUI: a person pilots, branches recorded episodes or takes over an agent."""
    from waa.gui.command import gui_command

    return gui_command(args)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="waa", description="World Action Agent harness")
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (add_args, fn) in _COMMANDS.items():
        p = sub.add_parser(name, help=(fn.__doc__ or "").strip().splitlines()[0], description=fn.__doc__)
        add_args(p)
        p.set_defaults(_run=fn)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    import waa  # noqa: F401  (sets the rendering / threading environment first)
    from waa.traces.errors import TraceFormatError
    from waa.world.errors import WorldError

    args = build_parser().parse_args(argv)
    try:
        return args._run(args)
    except (WorldError, TraceFormatError) as exc:  # a refused recorded file names itself: 'FILE: reason'
        print(f"waa {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"waa {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
