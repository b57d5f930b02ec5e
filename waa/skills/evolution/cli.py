"""``waa skills segment | learn | history | diff``: grow a library from demonstrations and inspect its versions.

:func:`add_parsers` adds the subcommands to the ``waa skills`` parser; :data:`COMMANDS` runs them
(``waa.skills.cli`` dispatches to it).
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import sys
from dataclasses import replace
from pathlib import Path
from typing import Any

#: The evolution roles, each with its own endpoint (``models.<role>`` of an episode document).
EVOLUTION_ROLES = {"learner": "Learner", "editor": "Editor", "reviewer": "Reviewer"}


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """Declare the evolution subcommands on ``waa skills``."""
    from waa.config_flags import IntArg, PathArg, PatternArg, env_var_arg, url_arg
    from waa.skills.demos.quota import ALL
    from waa.skills.evolution.learn_plan import DEFAULT_PER_TASK
    from waa.skills.library import BUILTIN

    demos = PathArg("any", suffixes=(".hdf5", ".h5"), what="an episode folder, a .hdf5 file or a folder of them")
    library = PathArg("dir", specials=BUILTIN, what="a library folder, seed or expert", versioned=True)
    version = PatternArg(re.compile(r"v?[0-9][0-9A-Za-z.-]*"), "a version, e.g. 1 or v3")
    seg = sub.add_parser("segment", help="cut a demonstration at its state changes; a line per segment, JSON out")
    seg.add_argument(
        "run_dir", type=demos, help="episode folder, a LIBERO/robomimic/robosuite .hdf5 file, or a folder of them"
    )
    seg.add_argument(
        "--out",
        type=PathArg("file", output=True),
        help="JSON file (default RUN_DIR/segments.json; FILE.segments.json for HDF5)",
    )
    seg.add_argument(
        "--no-restore", action="store_true", help="do not restore states in a simulator (no poses, no contacts)"
    )
    seg.add_argument(
        "--no-canvas", action="store_true", help="replay HDF5 states without composing a Canvas at every boundary"
    )
    seg.add_argument(
        "--demos-per-task",
        type=IntArg(1, presets={"all": ALL}),
        default=ALL,
        metavar="N",
        help="demonstrations of each task taken from HDF5 files (default: all)",
    )
    learn = sub.add_parser("learn", help="grow a library from demonstrations: Learner -> Editor <-> Reviewer")
    learn.add_argument(
        "--demos",
        nargs="+",
        required=True,
        type=demos,
        help="episode folders, .hdf5 files or folders holding them (e.g. a LIBERO-90 folder of <task>_demo.hdf5)",
    )
    learn.add_argument(
        "--library",
        type=PathArg("dir", output=True),
        help="library folder (grown in place; every edit a new version); required unless --dry-run",
    )
    learn.add_argument(
        "--demos-per-task",
        type=IntArg(1, presets={"all": ALL}),
        default=DEFAULT_PER_TASK,
        metavar="N",
        help=f"demonstrations of each task taken from .hdf5 files (default {DEFAULT_PER_TASK}, as the paper; "
        "'all' for every one); episode folders are all taken",
    )
    learn.add_argument(
        "--dry-run",
        action="store_true",
        help="read and replay the demonstrations, list what would be learned (task, file, demo, events); no model",
    )
    learn.add_argument(
        "--from", dest="start_from", type=library, help="create --library from this library first (e.g. seed)"
    )
    learn.add_argument(
        "--config",
        metavar="FILE",
        type=PathArg("file", suffixes=(".json", ".yaml", ".yml")),
        help="episode document whose models.main / learner / editor / reviewer name the endpoints; flags override",
    )
    learn.add_argument("--model", help="model of every role that names none (else $WAA_MODEL)")
    learn.add_argument(
        "--base-url",
        type=url_arg(),
        help="OpenAI-compatible endpoint of every role that names none (else $WAA_BASE_URL)",
    )
    learn.add_argument("--api-key-env", type=env_var_arg(), help="variable holding the API key of that endpoint")
    for role, who in EVOLUTION_ROLES.items():
        learn.add_argument(f"--{role}-model", help=f"model of the {who} (default: --model)")
        learn.add_argument(f"--{role}-base-url", type=url_arg(), help=f"endpoint of the {who} (default: --base-url)")
        learn.add_argument(
            f"--{role}-api-key-env",
            type=env_var_arg(),
            help=f"variable holding the {who}'s key (default: --api-key-env when at its URL)",
        )
    learn.add_argument(
        "--max-rounds", type=IntArg(1), default=3, help="Editor <-> Reviewer rounds before deferring (K)"
    )
    learn.add_argument("--no-restore", action="store_true", help="do not restore trace states in a simulator")
    hist = sub.add_parser("history", help="every version of a library with what changed and from which evidence")
    hist.add_argument("--library", default=".", type=PathArg("dir"), help="library folder (default: current folder)")
    hist.add_argument("--verbose", "-v", action="store_true", help="also the rationale and the reviewer's issues")
    diff = sub.add_parser("diff", help="what changed between two versions of a library")
    diff.add_argument("v1", type=version, help="older version (e.g. 1)")
    diff.add_argument("v2", type=version, help="newer version (e.g. 3)")
    diff.add_argument("--library", default=".", type=PathArg("dir"), help="library folder (default: current folder)")


def _segment(args: argparse.Namespace) -> int:
    from waa.skills.demos import Replayer, list_demonstrations
    from waa.skills.demos.boundary_canvas import CanvasWriter
    from waa.skills.segment import demo_line, segment, segment_line, segmentation_record, write_segments

    src = Path(args.run_dir)
    sources = list_demonstrations(src, per_task=args.demos_per_task)
    out = Path(args.out) if args.out else (src / "segments.json" if src.is_dir() else src.with_suffix(".segments.json"))
    canvases = CanvasWriter(out.with_suffix(".canvas"))
    records = []
    with Replayer() as replayer:
        for source in sources:  # one at a time: a replay's Canvases are written, then let go
            demo = source.read(restore=not args.no_restore, canvas=not args.no_canvas, replayer=replayer)
            segs = segment(demo)
            print(demo_line(demo, segs))
            for note in demo.notes:
                print(f"  note: {note}")
            for s in segs:
                print(segment_line(s))
            records.append(segmentation_record(demo, segs, canvases.write(demo)))
    write_segments(out, records[0] if len(records) == 1 else {"demonstrations": records})
    if any(r["demonstration"]["canvases"] for r in records):
        print(f"Canvases at the segment boundaries: {canvases.folder}")
    print(f"segments: {out}")
    return 0


def _learn(args: argparse.Namespace) -> int:
    from waa.models.client import ChatBackend
    from waa.models.errors import ModelError
    from waa.skills.evolution.config import EvolutionConfig
    from waa.skills.evolution.errors import EvolutionError
    from waa.skills.evolution.learn import learn
    from waa.skills.library import resolve
    from waa.skills.recorded import check_tree, open_folder

    if args.dry_run:
        return _learn_dry_run(args)
    if not args.library:
        raise EvolutionError("--library is required (unless --dry-run)")
    lib = Path(args.library)
    if not lib.exists():
        if not args.start_from:
            raise EvolutionError(f"{lib} does not exist; pass --from seed (or another library) to start it")
        src = resolve(args.start_from)
        if src is None or not src.is_dir():
            raise EvolutionError(f"--from {args.start_from}: no such library")
        check_tree(open_folder(src))  # the copy follows links: none may lead out of the source library
        shutil.copytree(src, lib, ignore=shutil.ignore_patterns(".*", "__pycache__"))
        print(f"started {lib} from {src}")
    try:
        endpoints = learn_endpoints(args)
        for cfg in endpoints.values():
            cfg.resolve_api_key()
    except ModelError as e:
        raise EvolutionError(str(e)) from e
    summary = learn(
        args.demos,
        lib,
        *(ChatBackend(endpoints[role], role=role) for role in EVOLUTION_ROLES),
        EvolutionConfig(max_rounds=args.max_rounds),
        restore=not args.no_restore,
        per_task=args.demos_per_task,
    )
    skipped = [r for r in summary.reports if r.note.startswith("skipped:") and not r.frames]
    if skipped and len(skipped) == len(summary.reports):  # nothing was learned from: the input was unusable
        raise EvolutionError(f"no demonstration could be read ({'; '.join(f'{r.name}: {r.note}' for r in skipped)})")
    print(summary.line())
    for r in summary.reports:
        for o in r.outcomes:
            if o.status == "deferred":
                print(f"  deferred ({r.name}): {o.reason}")
    return 0


def _learn_dry_run(args: argparse.Namespace) -> int:
    """What ``learn`` would learn from, without a model or a library (the demonstrations are still replayed)."""
    from waa.skills.evolution.errors import EvolutionError
    from waa.skills.evolution.learn_plan import dry_run_lines, read_inputs

    # no Canvas: nothing would look at it
    with read_inputs(args.demos, restore=not args.no_restore, per_task=args.demos_per_task, canvas=False) as inputs:
        for line in dry_run_lines(inputs):
            print(line)
    if not inputs.entries:
        raise EvolutionError(f"no demonstration could be read ({'; '.join(f'{p}: {w}' for p, w in inputs.failed)})")
    return 0


def learn_endpoints(args: argparse.Namespace) -> dict[str, Any]:
    """The resolved endpoint (:class:`~waa.models.config.ModelConfig`) of each evolution role.

    Like an episode's roles: a role's own flags, then its ``models.<role>`` entry in ``--config``; what
    it leaves unset is the main endpoint's (``--model`` / ``--base-url`` / ``--api-key-env``, then
    ``models.main``, then ``$WAA_MODEL`` / ``$WAA_BASE_URL``), by :meth:`ModelConfig.over`.

    Raises:
        ModelConfigError: A document that does not parse, or no model for a role.
    """
    from waa.config_codec import ConfigError, from_dict, load_file
    from waa.models.config import ModelConfig, upgrade_models
    from waa.models.errors import ModelConfigError

    section: Any = {}
    if getattr(args, "config", None):
        try:
            section = upgrade_models(load_file(args.config).get("models") or {})
        except ConfigError as e:
            raise ModelConfigError(str(e)) from None

    def entry(role: str, **flags: str | None) -> ModelConfig:
        try:
            doc = from_dict(ModelConfig, section.get(role) or {}, f"models.{role}")
        except ConfigError as e:
            raise ModelConfigError(f"{args.config}: {e}") from None
        return replace(doc, **{k: v for k, v in flags.items() if v is not None})

    main = entry("main", model=args.model, base_url=args.base_url, api_key_env=args.api_key_env)
    main = replace(
        main,
        model=main.model or os.environ.get("WAA_MODEL") or None,
        base_url=main.base_url or os.environ.get("WAA_BASE_URL") or None,
    )
    out = {}
    for role in EVOLUTION_ROLES:
        flags = {k: getattr(args, f"{role}_{k}", None) for k in ("model", "base_url", "api_key_env")}
        out[role] = entry(role, **flags).over(main).resolved()
    return out


def _history(args: argparse.Namespace) -> int:
    from waa.skills.history import live_version, versions

    records = versions(args.library)
    if not records:
        print(f"{args.library}: no history yet (versions are recorded by `waa skills learn`)")
        return 0
    for r in records:
        print(r.line())
        if args.verbose and r.edit:
            print(f"        why: {r.edit.get('rationale', '')}")
            if r.edit.get("calls"):
                print(f"        model calls: {Path(args.library) / r.edit['calls']}")
            for rnd in r.edit.get("rounds", []):
                print(f"        round {rnd['round']}: {rnd['verdict']} {'; '.join(rnd.get('issues', []))}")
    print(f"live: v{live_version(Path(args.library))}")
    return 0


def _diff(args: argparse.Namespace) -> int:
    from waa.skills.history import diff

    text = diff(args.library, args.v1, args.v2)
    sys.stdout.write(text or f"v{args.v1} and v{args.v2} are identical\n")
    return 0


COMMANDS = {"segment": _segment, "learn": _learn, "history": _history, "diff": _diff}


def main(argv: list[str] | None = None) -> int:
    """Run one evolution subcommand without the rest of ``waa`` (``python -m waa.skills.evolution.cli``)."""
    from waa.models.errors import ModelError
    from waa.skills.errors import SkillError
    from waa.traces.errors import TraceFormatError

    p = argparse.ArgumentParser(prog="waa skills")
    add_parsers(p.add_subparsers(dest="skills_command", required=True))
    args = p.parse_args(argv)
    try:
        return COMMANDS[args.skills_command](args)
    except (SkillError, ModelError, TraceFormatError) as e:
        print(f"waa skills {args.skills_command}: error: {' '.join(str(e).split())}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
