"""Flags and bodies of ``waa eval``, ``waa report`` and ``waa compare`` (``waa/cli.py`` registers them).

Only argparse is imported at module level so that ``waa --help`` stays fast.
"""

from __future__ import annotations

import argparse
import sys


def add_eval_args(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("what to run")
    g.add_argument(
        "--suite",
        action="append",
        default=[],
        help="suite or prefix, repeatable: libero_pro, libero_pro/object_swap, robosuite (see `waa tasks`)",
    )
    g.add_argument(
        "--tasks", nargs="+", default=[], help="individual tasks, e.g. robosuite/lift libero_pro/goal_task/3"
    )
    g.add_argument("--episodes", type=int, default=6, help="episodes per task (paper: 6, i.e. 60 per split)")
    g.add_argument("--inits", type=int, nargs="+", help="init indices used for every task (default: seeded draw)")
    g.add_argument("--seed", type=int, default=0, help="seed of the per-task init draw (default 0)")
    g.add_argument("--dry-run", action="store_true", help="list the planned episodes and exit")
    g = p.add_argument_group("pilot and harness")
    g.add_argument("--pilot", default="scripted", help="pilot registry name (default scripted)")
    g.add_argument(
        "--pilot-option",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="pilot keyword argument, repeatable; VALUE is read as JSON when it parses (model=..., base_url=...)",
    )
    g.add_argument(
        "--pilot-module", action="append", default=[], help="module to import in each worker (registers pilots)"
    )
    g.add_argument("--source", default="sim", help="point-cloud source: sim | rgbd")
    g.add_argument("--grounding", default="sim", help="grounding backend (sim is privileged)")
    g.add_argument("--profile", default="pixel_xy", help="Canvas coordinates: pixel_xy | norm_xy_1000 | norm_yx_1000")
    g.add_argument("--no-finish-task", action="store_true", help="remove finish_task from the tools")
    g.add_argument("--max-turns", type=int, default=50, help="main-agent turns per episode (paper: 50)")
    g.add_argument("--max-ops", type=int, default=50, help="physical operations per episode (paper: 50)")
    g.add_argument("--max-wall-s", type=float, default=3600.0, help="episode wall-time budget, s (paper: 3600)")
    g = p.add_argument_group("execution")
    g.add_argument("--out", help="results folder (default runs/eval/<pilot>); re-run the same command to resume")
    g.add_argument(
        "--workers", type=int, help="episodes at once: local processes (default 1) or Ray tasks (default: cluster CPUs)"
    )
    g.add_argument(
        "--watchdog-s", type=float, help="kill an episode process after this long (default max-wall-s + 300)"
    )
    g.add_argument(
        "--episodes-per-process",
        type=int,
        default=1,
        help="run up to N consecutive episodes of one task in one process: saves the interpreter start "
        "and imports, but departs from the paper's fresh-process protocol (default 1)",
    )
    g.add_argument("--retry-crashed", action="store_true", help="re-run episodes that crashed or timed out")
    g.add_argument("--ray-address", help="run on Ray: auto, HOST:PORT, or local (starts Ray on this machine)")
    g.add_argument("--ray-cpus", type=float, default=1.0, help="CPUs Ray reserves per episode (default 1)")
    g.add_argument("--no-bar", action="store_true", help="no progress bar (lines only)")


def eval_command(args: argparse.Namespace) -> int:
    from waa.eval.config import EvalConfig, parse_pilot_options
    from waa.eval.errors import EvalError
    from waa.eval.runner import pending_jobs, run_eval

    try:
        config = EvalConfig(
            out=args.out or f"runs/eval/{args.pilot}",
            suites=tuple(args.suite),
            tasks=tuple(args.tasks),
            episodes_per_task=args.episodes,
            inits=tuple(args.inits) if args.inits else None,
            seed=args.seed,
            pilot=args.pilot,
            pilot_options=parse_pilot_options(args.pilot_option),
            pilot_modules=tuple(args.pilot_module),
            source=args.source,
            grounding=args.grounding,
            profile=args.profile,
            finish_task=not args.no_finish_task,
            max_turns=args.max_turns,
            max_ops=args.max_ops,
            max_wall_s=args.max_wall_s,
            watchdog_s=args.watchdog_s,
            workers=args.workers,
            episodes_per_process=args.episodes_per_process,
            ray_address=args.ray_address,
            ray_cpus=args.ray_cpus,
            retry_crashed=args.retry_crashed,
        )
        if args.dry_run:
            jobs, todo = pending_jobs(config)
            left = {j.key for j in todo}
            for j in jobs:
                print(f"{j.task:<32} init {j.init_index:3d}  {'todo' if j.key in left else 'done'}")
            print(f"{len(jobs)} episodes, {len(todo)} to run", file=sys.stderr)
            return 0
        s = run_eval(config, bar=False if args.no_bar else None)
    except EvalError as e:
        print(f"waa eval: error: {e}", file=sys.stderr)
        return 2
    for p in s.reports:
        print(p)
    if s.interrupted:
        return 130
    total = s.skipped + s.ran
    print(f"waa eval: {total}/{s.planned} episodes in {s.run_dir}; tables: {s.run_dir}/tables.md")
    return 0


def add_report_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("run_dir", help="a `waa eval` results folder")
    p.add_argument("--print", action="store_true", help="also print tables.md")


def report_command(args: argparse.Namespace) -> int:
    from pathlib import Path

    from waa.eval.errors import EvalError
    from waa.eval.report import TABLES_FILE, write_reports

    try:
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
    p.add_argument("run_a", help="first results folder (A)")
    p.add_argument("run_b", help="second results folder (B)")
    p.add_argument("--out", help="also write the Markdown here")


def compare_command(args: argparse.Namespace) -> int:
    from pathlib import Path

    from waa.eval.compare import compare_runs
    from waa.eval.errors import EvalError

    try:
        text = compare_runs(args.run_a, args.run_b)
    except EvalError as e:
        print(f"waa compare: error: {e}", file=sys.stderr)
        return 2
    print(text)
    if args.out:
        Path(args.out).write_text(text + "\n", encoding="utf-8")
    return 0
