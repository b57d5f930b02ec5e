"""Flags and bodies of ``waa eval``, ``waa report`` and ``waa compare`` (``waa/cli.py`` registers them).

Only argparse is imported at module level so that ``waa --help`` stays fast.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import warnings
from collections.abc import Iterator

#: Fields of the episode document each episode gets from the plan, not from flags.
EVAL_SKIP = ("task", "init", "out")


def _ray_address(text: str) -> str:
    """``auto``, ``local``, or ``[ray://]HOST:PORT``."""
    host, sep, port = text.removeprefix("ray://").rpartition(":")
    if text in ("auto", "local") or (sep and host and port.isdigit() and 0 < int(port) < 65536):
        return text
    raise ValueError(f"expected auto, local or HOST:PORT (e.g. 10.0.0.5:6379), got {text!r}")


def add_eval_args(p: argparse.ArgumentParser) -> None:
    from waa.commands import MODULE, SUITE, TASK
    from waa.config_flags import FloatArg, IntArg, LookupArg, PathArg
    from waa.episode.cli import CONFIG_FILE

    g = p.add_argument_group("what to run")
    g.add_argument(
        "--suite",
        action="append",
        default=[],
        type=SUITE,
        help="suite or prefix, repeatable: libero_pro, libero_pro/object_swap, robosuite (see `waa tasks`)",
    )
    g.add_argument(
        "--tasks", nargs="+", default=[], type=TASK, help="individual tasks, e.g. robosuite/lift libero_pro/goal_task/3"
    )
    g.add_argument("--episodes", type=IntArg(1), help="episodes per task (default 6, the paper's: 60 per split)")
    g.add_argument("--inits", type=IntArg(0), nargs="+", help="init indices used for every task (default: seeded draw)")
    g.add_argument("--seed", type=IntArg(0), help="seed of the per-task init draw (default 0)")
    g.add_argument("--init-offset", type=IntArg(0), help="skip the first N init states of each task's draw (default 0)")
    g.add_argument("--dry-run", action="store_true", help="list the planned episodes and exit")
    from waa.episode.cli import add_episode_flags

    g = p.add_argument_group("the episode document (as for `waa run`; every episode runs with it)")
    g.add_argument(
        "--config",
        metavar="FILE",
        type=CONFIG_FILE,
        help="an eval document (suites, episodes_per_task, ..., episode: {...}; e.g. configs/paper/*.yaml) or an "
        "episode document (.json / .yaml); flags override it",
    )
    g.add_argument(
        "--pilot-module",
        action="append",
        default=[],
        type=MODULE,
        help="module to import in each worker (registers pilots)",
    )
    add_episode_flags(g, skip=EVAL_SKIP)
    g = p.add_argument_group("execution")
    g.add_argument(
        "--out",
        type=PathArg("dir", output=True),
        help="results folder (default runs/eval/<pilot>); re-run the same command to resume",
    )
    g.add_argument(
        "--workers",
        type=IntArg(1),
        help="episodes at once: local processes (default 1) or Ray tasks (default: cluster CPUs)",
    )
    g.add_argument(
        "--watchdog-s",
        type=FloatArg(0, lo_open=True),
        help="kill an episode process after this long (default max-wall-s + 300)",
    )
    g.add_argument(
        "--episodes-per-process",
        type=IntArg(1),
        help="run up to N consecutive episodes of one task in one process: saves the interpreter start "
        "and imports, but departs from the paper's fresh-process protocol (default 1)",
    )
    g.add_argument("--retry-crashed", action="store_true", help="re-run episodes that crashed or timed out")
    g.add_argument(
        "--ray-address",
        type=LookupArg(_ray_address, "auto, local or HOST:PORT"),
        help="run on Ray: auto, HOST:PORT, or local (starts Ray on this machine)",
    )
    g.add_argument("--ray-cpus", type=FloatArg(0, lo_open=True), help="CPUs Ray reserves per episode (default 1)")
    g.add_argument("--no-bar", action="store_true", help="no progress bar (lines only)")


def split_eval_document(doc: dict) -> tuple[dict, dict]:
    """``(eval fields, episode document)`` of a ``--config`` file.

    An eval document (what ``configs/paper/`` holds) has the fields of :class:`~waa.eval.config.EvalConfig`
    with the episode document under ``episode``; any other document is an episode document alone.
    """
    if "episode" in doc or "suites" in doc or "episodes_per_task" in doc:
        plan = {k: v for k, v in doc.items() if k != "episode"}
        return plan, dict(doc.get("episode") or {})
    return {}, doc


def eval_command(args: argparse.Namespace) -> int:
    import importlib

    from waa.config_codec import ConfigError, load_file
    from waa.episode.build import pin_skills
    from waa.episode.cli import check_startable, episode_document
    from waa.episode.config import EpisodeConfig
    from waa.eval.config import EvalConfig
    from waa.eval.errors import EvalError
    from waa.eval.runner import pending_jobs, run_eval

    try:
        for mod in args.pilot_module:  # third-party pilots register before the document is checked
            importlib.import_module(mod)
        plan, base = split_eval_document(load_file(args.config) if args.config else {})
        episode = EpisodeConfig.from_dict(episode_document(args, base))
        check_startable(episode)  # a pilot option the pilot does not take, before a worker is started
        if not args.dry_run:  # a plan is listed before its library exists (configs/paper: learn it first)
            episode = pin_skills(episode)  # a broken library stops here; every row records the same one
        if episode.task:
            raise ConfigError("an eval's tasks come from --suite / --tasks; remove task from the config file")
        flags = {
            "out": args.out,
            "suites": tuple(args.suite) or None,
            "tasks": tuple(args.tasks) or None,
            "episodes_per_task": args.episodes,
            "inits": tuple(args.inits) if args.inits else None,
            "seed": args.seed,
            "init_offset": args.init_offset,
            "pilot_modules": tuple(args.pilot_module) or None,
            "watchdog_s": args.watchdog_s,
            "workers": args.workers,
            "episodes_per_process": args.episodes_per_process,
            "ray_address": args.ray_address,
            "ray_cpus": args.ray_cpus,
            "retry_crashed": args.retry_crashed or None,
        }
        record = {**plan, **{k: v for k, v in flags.items() if v is not None}, "episode": episode.to_dict()}
        record.setdefault("out", f"runs/eval/{episode.pilot.type}")
        if args.suite or args.tasks:  # what to run comes from the flags alone when they name any
            record["suites"], record["tasks"] = tuple(args.suite), tuple(args.tasks)
        config = EvalConfig.from_record(record)
        if args.dry_run:
            jobs, todo = pending_jobs(config)
            left = {j.key for j in todo}
            for j in jobs:
                print(f"{j.task:<32} init {j.init_index:3d}  {'todo' if j.key in left else 'done'}")
            print(f"{len(jobs)} episodes, {len(todo)} to run", file=sys.stderr)
            return 0
        s = run_eval(config, bar=False if args.no_bar else None)
    except (EvalError, ConfigError, ImportError) as e:
        print(f"waa eval: error: {e}", file=sys.stderr)
        return 2
    for p in s.reports:
        print(p)
    if s.interrupted:
        return 130
    total = s.skipped + s.ran
    print(f"waa eval: {total}/{s.planned} episodes in {s.run_dir}; tables: {s.run_dir}/tables.md")
    return 0


@contextlib.contextmanager
def _warnings_as_lines(name: str) -> Iterator[None]:
    """Print each warning raised inside (a skipped results line, a trace left out) as one ``waa NAME: warning:``."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", UserWarning)
        try:
            yield
        finally:
            for w in caught:
                if w.category is UserWarning:
                    print(f"waa {name}: warning: {w.message}", file=sys.stderr)
                else:  # a library's own warning: shown as it would have been
                    warnings.showwarning(w.message, w.category, w.filename, w.lineno)


def add_report_args(p: argparse.ArgumentParser) -> None:
    from waa.config_flags import PathArg

    p.add_argument("run_dir", type=PathArg("dir"), help="a `waa eval` results folder")
    p.add_argument("--print", action="store_true", help="also print tables.md")


def report_command(args: argparse.Namespace) -> int:
    from pathlib import Path

    from waa.eval.errors import EvalError
    from waa.eval.report import TABLES_FILE, write_reports

    try:
        with _warnings_as_lines("report"):
            paths = write_reports(args.run_dir)
    except EvalError as e:
        print(f"waa report: error: {e}", file=sys.stderr)
        return 2
    for path in paths:
        print(path)
    if args.print:
        print((Path(args.run_dir) / TABLES_FILE).read_text())
    return 0


def add_compare_args(p: argparse.ArgumentParser) -> None:
    from waa.config_flags import PathArg

    p.add_argument("run_a", type=PathArg("dir"), help="first results folder (A)")
    p.add_argument("run_b", type=PathArg("dir"), help="second results folder (B)")
    p.add_argument("--out", type=PathArg("file", output=True), help="also write the Markdown here")


def compare_command(args: argparse.Namespace) -> int:
    from pathlib import Path

    from waa.eval.compare import compare_runs
    from waa.eval.errors import EvalError

    try:
        with _warnings_as_lines("compare"):
            text = compare_runs(args.run_a, args.run_b)
    except EvalError as e:
        print(f"waa compare: error: {e}", file=sys.stderr)
        return 2
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n", encoding="utf-8")
    return 0
