"""``waa skills list | show | validate | capture``: write, inspect and check skill libraries."""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

from waa.commands import command, one_line
from waa.config_flags import IntArg, PathArg, PatternArg, name_arg
from waa.skills.errors import SkillError, SkillValidationError
from waa.skills.library import BUILTIN

#: A skill library: its folder, or the name of a shipped one (``seed``, ``expert``).
LIBRARY = PathArg(
    "dir", specials=BUILTIN, what="a library folder (PATH@VERSION: a version), seed or expert", versioned=True
)
#: ``--to SKILL/STATE`` (or ``SKILL/states/STATE``): a state of a skill inside ``--library``.
_STATE_TARGET = PatternArg(
    re.compile(r"(?!.*\.\.)[^/\s]+(/states)?/[a-z0-9_-]+"), "SKILL/STATE, e.g. pick_place/grasped"
)
#: A reference id, as the capture checks it.
_REFERENCE_ID = PatternArg(re.compile(r"[a-z0-9_-]+"), "an id of lower-case letters, digits, '_' or '-'")


def _library_arg(p: argparse.ArgumentParser, default: str | None = "seed") -> None:
    shown = "every shipped library" if default is None else f"the shipped {default} skills"
    p.add_argument("--skills", default=default, type=LIBRARY, help=f"library: PATH, seed or expert (default: {shown})")


def _skills_args(p: argparse.ArgumentParser) -> None:
    sub = p.add_subparsers(dest="skills_command", required=True)
    ls = sub.add_parser("list", help="the skills of a library (default: of every shipped one) with their descriptions")
    _library_arg(ls, default=None)
    show = sub.add_parser("show", help="one skill's full text and state cards")
    show.add_argument("name", help="skill id (see `waa skills list`)")
    _library_arg(show)
    val = sub.add_parser("validate", help="check a library or one skill folder; every problem as FILE:LINE")
    val.add_argument(
        "dir", nargs="?", default="seed", type=LIBRARY, help="library or skill folder, seed (default) or expert"
    )
    cap = sub.add_parser("capture", help="crop a Canvas panel of a recorded turn into a state card")
    cap.add_argument("run_dir", type=PathArg("dir"), help="episode folder (holds episode.json, turns.jsonl, canvas/)")
    cap.add_argument("--turn", type=IntArg(1), required=True, help="1-based turn number")
    cap.add_argument(
        "--panel", required=True, type=name_arg(), help="panel name: now | contact_front | contact_side | wrist"
    )
    cap.add_argument(
        "--to", required=True, type=_STATE_TARGET, help="SKILL/STATE inside --library (the skill must exist)"
    )
    cap.add_argument(
        "--library", default=".", type=PathArg("dir"), help="library folder holding SKILL (default: current folder)"
    )
    cap.add_argument("--negative", action="store_true", help="a negative reference (a failure to tell apart)")
    cap.add_argument("--id", type=_REFERENCE_ID, help="reference id (default STATE_PANEL_tTURN)")
    cap.add_argument("--caption", default="", help="what the crop shows")
    cap.add_argument("--holds", help="what holds in the state (needed when the state card is new)")
    cap.add_argument("--check", action="append", default=[], help="an observable outcome check (repeatable)")
    from waa.skills.evolution.cli import add_parsers

    add_parsers(sub)  # segment | learn | history | diff (issue 12)


@command("skills", _skills_args)
def _skills(args: argparse.Namespace) -> int:
    """Skill libraries: list, show, validate, capture references from traces; segment, learn, history, diff."""
    from waa.models.errors import ModelError
    from waa.traces.errors import TraceFormatError

    try:
        return _COMMANDS[args.skills_command](args)
    except SkillValidationError as e:
        for p in e.problems:
            print(p, file=sys.stderr)
        print(f"waa skills {args.skills_command}: {len(e.problems)} problem(s)", file=sys.stderr)
        return 1
    except (SkillError, ModelError, TraceFormatError) as e:  # a refused file names itself: 'FILE: reason'
        print(f"waa skills {args.skills_command}: error: {one_line(e)}", file=sys.stderr)
        return 2


def _load(spec: str):
    from waa.skills.errors import SkillError
    from waa.skills.library import SkillLibrary, resolve

    root = resolve(spec)
    if root is None:
        raise SkillError("--skills none names no library; pass a folder or seed")
    return SkillLibrary.load(root)


def _list(args: argparse.Namespace) -> int:
    for spec in BUILTIN if args.skills is None else (args.skills,):
        lib = _load(spec)
        i = lib.info
        print(f"library {i.name} version {i.version} {i.hash} ({i.skills} skills) at {i.path}")
        width = max(len(n) for n in lib.names())
        for s in lib.skills.values():
            refs = len(s.references())
            print(f"  {s.name:<{width}}  v{s.version}  {len(s.states)} states, {refs} images  {s.description}")
    return 0


def _show(args: argparse.Namespace) -> int:
    s = _load(args.skills).get(args.name)
    print(s.text)
    print(f"\nprovenance: {s.provenance}\nfolder: {s.folder}\nSTATE CARDS")
    for card in s.states.values():
        print(f"- {card.id}: {card.holds}")
        for c in card.checks:
            print(f"    check: {c}")
        for r in card.references:
            print(f"    image {r.id} ({r.polarity}, {r.panel}): {r.caption}  [{r.image}]")
    return 0


def _validate(args: argparse.Namespace) -> int:
    from waa.skills.library import check_library, content_hash, resolve

    root = resolve(args.dir)
    if root is None:
        print("waa skills validate: 'none' is no library", file=sys.stderr)
        return 2
    manifest, skills, problems = check_library(root)
    if problems:
        raise SkillValidationError(str(root), problems)
    print(
        f"ok: {len(skills)} skill(s) valid in {root} (library {manifest.get('name')} "
        f"version {manifest.get('version')}, {content_hash(root)})"
    )
    return 0


def _capture(args: argparse.Namespace) -> int:
    from waa.skills.capture import CaptureRequest, capture

    to = Path(args.to)
    parts = to.parts
    state_dir = Path(args.library) / (to if "states" in parts else Path(*parts[:-1], "states", parts[-1]))
    req = CaptureRequest(
        run_dir=Path(args.run_dir),
        turn=args.turn,
        panel=args.panel,
        state_dir=state_dir,
        polarity="negative" if args.negative else "positive",
        reference_id=args.id,
        caption=args.caption,
        holds=args.holds,
        checks=tuple(args.check),
    )
    path = capture(req)
    print(f"captured {args.panel} of turn {args.turn} -> {path} (state card {state_dir / 'STATE.md'})")
    return 0


_COMMANDS = {"list": _list, "show": _show, "validate": _validate, "capture": _capture}

from waa.skills.evolution.cli import COMMANDS as _EVOLUTION_COMMANDS  # noqa: E402

_COMMANDS.update(_EVOLUTION_COMMANDS)
