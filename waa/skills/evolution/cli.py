"""``waa skills segment | learn | history | diff``: grow a library from demonstrations and inspect its versions.

:func:`add_parsers` adds the subcommands to the ``waa skills`` parser; :data:`COMMANDS` runs them
(``waa.skills.cli`` dispatches to it).
"""

from __future__ import annotations

import argparse
import re
import shutil
import sys
from pathlib import Path


def add_parsers(sub: argparse._SubParsersAction) -> None:
    """Declare the evolution subcommands on ``waa skills``."""
    from waa.config_flags import IntArg, PathArg, PatternArg, env_var_arg, url_arg

    demos = PathArg("any", suffixes=(".hdf5", ".h5"), what="an episode folder, a .hdf5 file or a folder of them")
    library = PathArg("dir", specials=("seed",), what="a library folder, or seed")
    version = PatternArg(re.compile(r"v?[0-9][0-9A-Za-z.-]*"), "a version, e.g. 1 or v3")
    seg = sub.add_parser("segment", help="cut a demonstration at its state changes; a line per segment, JSON out")
    seg.add_argument("run_dir", type=demos, help="episode folder, or a LIBERO/robomimic .hdf5 file")
    seg.add_argument(
        "--out",
        type=PathArg("file", output=True),
        help="JSON file (default RUN_DIR/segments.json; FILE.segments.json for HDF5)",
    )
    seg.add_argument(
        "--no-restore", action="store_true", help="do not restore states in a simulator (no poses, no contacts)"
    )
    learn = sub.add_parser("learn", help="grow a library from demonstrations: Learner -> Editor <-> Reviewer")
    learn.add_argument(
        "--demos", nargs="+", required=True, type=demos, help="episode folders, .hdf5 files or folders holding them"
    )
    learn.add_argument(
        "--library",
        required=True,
        type=PathArg("dir", output=True),
        help="library folder (grown in place; every edit a new version)",
    )
    learn.add_argument(
        "--from", dest="start_from", type=library, help="create --library from this library first (e.g. seed)"
    )
    learn.add_argument("--model", help="model of the Learner and the Editor (else $WAA_MODEL)")
    learn.add_argument("--reviewer-model", help="model of the Reviewer (default: --model)")
    learn.add_argument("--editor-model", help="model of the Editor (default: --model)")
    learn.add_argument("--base-url", type=url_arg(), help="OpenAI-compatible endpoint (else $WAA_BASE_URL)")
    learn.add_argument("--api-key-env", type=env_var_arg(), help="variable holding the API key")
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
    from waa.skills.demos import read_demonstrations
    from waa.skills.segment import segment, segment_line, segmentation_record, write_segments

    src = Path(args.run_dir)
    demos = read_demonstrations(src, restore=not args.no_restore)
    records = []
    for demo in demos:
        segs = segment(demo)
        print(f"{demo.name}: {len(demo.frames)} frames, {len(segs)} segments ({demo.instruction})")
        for s in segs:
            print(segment_line(s))
        records.append(segmentation_record(demo, segs))
    out = Path(args.out) if args.out else (src / "segments.json" if src.is_dir() else src.with_suffix(".segments.json"))
    write_segments(out, records[0] if len(records) == 1 else {"demonstrations": records})
    print(f"segments: {out}")
    return 0


def _learn(args: argparse.Namespace) -> int:
    from waa.models.client import ChatBackend
    from waa.models.config import ModelConfig
    from waa.models.errors import ModelError
    from waa.skills.evolution.config import EvolutionConfig
    from waa.skills.evolution.errors import EvolutionError
    from waa.skills.evolution.learn import learn
    from waa.skills.library import resolve

    lib = Path(args.library)
    if not lib.exists():
        if not args.start_from:
            raise EvolutionError(f"{lib} does not exist; pass --from seed (or another library) to start it")
        src = resolve(args.start_from)
        if src is None or not src.is_dir():
            raise EvolutionError(f"--from {args.start_from}: no such library")
        shutil.copytree(src, lib, ignore=shutil.ignore_patterns(".*", "__pycache__"))
        print(f"started {lib} from {src}")
    try:
        main = ModelConfig.from_env(args.model, args.base_url, args.api_key_env)
        editor = ModelConfig.from_env(args.editor_model or main.model, args.base_url, args.api_key_env)
        reviewer = ModelConfig.from_env(args.reviewer_model or main.model, args.base_url, args.api_key_env)
        for cfg in (main, editor, reviewer):
            cfg.resolve_api_key()
    except ModelError as e:
        raise EvolutionError(str(e)) from e
    summary = learn(
        args.demos,
        lib,
        ChatBackend(main, role="learner"),
        ChatBackend(editor, role="editor"),
        ChatBackend(reviewer, role="reviewer"),
        EvolutionConfig(max_rounds=args.max_rounds),
        restore=not args.no_restore,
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

    p = argparse.ArgumentParser(prog="waa skills")
    add_parsers(p.add_subparsers(dest="skills_command", required=True))
    args = p.parse_args(argv)
    try:
        return COMMANDS[args.skills_command](args)
    except (SkillError, ModelError) as e:
        print(f"waa skills {args.skills_command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
