"""The ``waa`` command. Each subcommand is a thin wrapper over a room's function.

Every flag answers a value it cannot use with one line, ``waa CMD: error: ...``, and exit code 2,
before any work starts: its type (:mod:`waa.config_flags`: bounds, path kinds, registry names)
refuses it when parsed, or the command's checks raise one of :func:`user_errors`, which
:func:`main` reports (``tests/test_cli_bad_flags.py`` gives every flag bad values).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from waa.commands import COMMANDS, SUITE, TASK, Parser, command, one_line
from waa.config_flags import IntArg, PathArg


def _tasks_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--suite", type=SUITE, help="only this suite, e.g. libero_pro/spatial_swap, libero_pro, robosuite")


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
    p.add_argument("task", type=TASK, help="registry name, e.g. libero_pro/spatial_swap/3 (see `waa tasks`)")
    p.add_argument("--init", type=IntArg(0), default=0, help="init-state index (default 0)")
    p.add_argument("--out", required=True, type=PathArg("dir", output=True), help="output folder")
    p.add_argument("--size", type=IntArg(16, 4096), default=256, help="image size in pixels (square, 16..4096)")
    p.add_argument(
        "--cameras", nargs="*", choices=SCENE_CAMERAS, help="scene cameras to render (default: all standard ones)"
    )


#: Cameras the benchmarks' scenes have (LIBERO's add galleryview); a scene without one says so when built.
SCENE_CAMERAS = (
    "agentview",
    "robot0_eye_in_hand",
    "frontview",
    "sideview",
    "birdview",
    "robot0_robotview",
    "galleryview",
)


@command("snapshot", _snapshot_args)
def _snapshot(args: argparse.Namespace) -> int:
    """Write a PNG per camera and the scene point cloud (PLY) of a task's init state."""
    from waa.world import get_task
    from waa.world.snapshot import write_snapshot

    get_task(args.task).check_init_index(args.init)  # before the output folder is made or a scene built
    for p in write_snapshot(args.task, args.init, args.out, args.cameras, args.size):
        print(p)
    return 0


#: Parts of the episode document ``waa canvas`` does not use (it composes one Canvas, no episode).
_CANVAS_SKIP = ("out", "pilot", "models", "skills", "harness.grounding", "harness.finish_task", "harness.control")


def _canvas_args(p: argparse.ArgumentParser) -> None:
    from waa.episode.cli import add_episode_flags

    add_episode_flags(p, skip=_CANVAS_SKIP)
    p.add_argument(
        "--out",
        dest="png",
        default="canvas.png",
        type=PathArg("file", output=True),
        help="output PNG (a .json calibration goes beside it)",
    )
    p.add_argument("--preview", action="store_true", help="draw a sample proposal's ghost")


@command("canvas", _canvas_args)
def _canvas(args: argparse.Namespace) -> int:
    """Write the Canvas (NOW, Contact Front/Side, wrist) of a task's init state."""
    from pathlib import Path

    from waa.config_codec import ConfigError
    from waa.episode.cli import check_startable, episode_document
    from waa.episode.config import EpisodeConfig
    from waa.workspace.snapshot import write_canvas

    cfg = EpisodeConfig.from_dict(episode_document(args))
    if not cfg.task:
        raise ConfigError("name a task, e.g. robosuite/lift (see `waa tasks`)")
    check_startable(cfg)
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


# The other rooms' subcommands register themselves into waa.commands when imported; the CLI imports
# them (never the reverse), so every subcommand is there however `waa` is started.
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
    """The ``waa`` parser with every registered subcommand (and their subcommands)."""
    parser = Parser(prog="waa", description="World Action Agent harness")
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (add_args, fn) in COMMANDS.items():
        p = sub.add_parser(name, help=(fn.__doc__ or "").strip().splitlines()[0], description=fn.__doc__)
        add_args(p)
        p.set_defaults(_run=fn)
    return parser


def command_path(parser: argparse.ArgumentParser, args: argparse.Namespace) -> str:
    """The subcommand chain ``args`` was parsed for: ``run``, ``skills validate``, ``sft export``."""
    names: list[str] = []
    while True:
        subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
        chosen = getattr(args, subs[0].dest, None) if subs else None
        if chosen is None:
            return " ".join(names)
        names.append(chosen)
        parser = subs[0].choices[chosen]


def user_errors() -> tuple[type[BaseException], ...]:
    """The project's errors that mean "this input cannot be used": bad settings, unknown names,
    refused files. Each carries a message for the person at the command line; anything else
    (a bug) keeps its traceback. Imported only when an exception is being matched."""
    from waa.config_codec import ConfigError
    from waa.eval.errors import EvalError
    from waa.gui.errors import GuiError
    from waa.models.errors import ModelError
    from waa.skills.errors import SkillError
    from waa.traces.errors import TraceError
    from waa.train.errors import TrainError
    from waa.world.errors import WorldError

    return (ConfigError, EvalError, GuiError, ModelError, SkillError, TraceError, TrainError, WorldError)


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``waa``; returns the exit code: one line ``waa CMD: error: ...`` and 2 for any input it cannot use.

    The parser refuses what a flag's type or choices refuse (:class:`Parser`: one line, no usage);
    the project's errors raised later (:func:`user_errors`: a config value, a refused recorded file,
    an unknown task) are caught here. A bug is no such error and keeps its traceback.
    """
    import waa  # noqa: F401  (sets the rendering / threading environment first)

    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as e:  # the parser printed its one error line (or the --help text)
        return e.code if isinstance(e.code, int) else (0 if e.code is None else 2)
    name = command_path(parser, args)
    try:
        return args._run(args)
    except KeyboardInterrupt:
        print(f"waa {name}: interrupted", file=sys.stderr)
        return 130
    except user_errors() as exc:  # a refused recorded file names itself: 'FILE: reason'
        print(f"waa {name}: error: {one_line(exc)}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
