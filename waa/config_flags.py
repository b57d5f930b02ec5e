"""Command-line flags generated from config dataclasses: one source for files and flags.

A config field becomes a flag by its metadata::

    max_turns: int = field(default=50, metadata=flag("--max-turns", "main-agent turn budget"))

:func:`add_flags` walks a config class (and its nested config classes) and declares every
such field on an ``argparse`` parser, with the type from the annotation and the default from
the dataclass; :func:`flag_overrides` returns the flags the user actually gave, as dotted
paths (``harness.control.max_turns``) to merge over a config file. Values are then checked
by the config classes themselves (see :mod:`waa.config_codec`), so a flag and a file entry
are validated by the same code.
"""

from __future__ import annotations

import argparse
import dataclasses
import types
import typing
from typing import Any

from waa.config_codec import _hints

_PREFIX = "cfg:"


def flag(name: str, help: str, positional: bool = False, invert: bool = False, **argparse_kw: Any) -> dict[str, Any]:
    """Field metadata making the field a command-line flag.

    Args:
        name: ``--flag-name`` (or a positional's name with ``positional=True``).
        help: One line for ``--help``; the default is appended.
        positional: Declare a positional argument instead of an option.
        invert: For a ``bool`` field that defaults to true: ``--no-x`` sets it false.
        argparse_kw: Further ``add_argument`` keywords (``choices``, ``metavar``...).
    """
    return {"flag": {"name": name, "help": help, "positional": positional, "invert": invert, **argparse_kw}}


def _scalar(tp: Any) -> Any:
    if typing.get_origin(tp) in (typing.Union, types.UnionType):
        alts = [a for a in typing.get_args(tp) if a is not type(None)]
        return alts[0] if len(alts) == 1 else str
    if typing.get_origin(tp) is typing.Literal:
        return type(typing.get_args(tp)[0])
    return tp


def _default_text(default: Any) -> str:
    if default is dataclasses.MISSING or default is None:
        return ""
    if isinstance(default, bool):
        return ""
    return f" (default {default})"


def add_flags(parser: argparse.ArgumentParser | Any, cls: type, prefix: str = "", skip: tuple[str, ...] = ()) -> None:
    """Declare every flagged field of ``cls`` (recursively) on ``parser``.

    Args:
        parser: A parser or argument group.
        cls: The config dataclass.
        prefix: Dotted path of ``cls`` inside the document (``harness.control``).
        skip: Dotted paths (and everything under them) to leave out: what a command does not use.
    """
    hints = _hints(cls)
    for f in dataclasses.fields(cls):
        path = f"{prefix}.{f.name}" if prefix else f.name
        if any(path == s or path.startswith(s + ".") for s in skip):
            continue
        tp = hints[f.name]
        inner = _scalar(tp)
        if dataclasses.is_dataclass(inner):
            add_flags(parser, inner, path, skip)
            continue
        spec = dict(f.metadata.get("flag") or {})
        if not spec:
            continue
        name, help_text = spec.pop("name"), spec.pop("help")
        positional, invert = spec.pop("positional"), spec.pop("invert")
        default = f.default if f.default is not dataclasses.MISSING else dataclasses.MISSING
        dest = _PREFIX + path
        if positional:
            parser.add_argument(dest, metavar=name, help=help_text, nargs=spec.pop("nargs", None), **spec)
        elif inner is bool:
            action = "store_false" if invert else "store_true"
            parser.add_argument(name, dest=dest, action=action, default=argparse.SUPPRESS, help=help_text, **spec)
        else:
            kw: dict[str, Any] = {"type": inner if inner in (int, float, str) else str, "metavar": f.name.upper()}
            kw.update(spec)
            parser.add_argument(
                name, dest=dest, default=argparse.SUPPRESS, help=help_text + _default_text(default), **kw
            )


def flag_overrides(args: argparse.Namespace) -> dict[str, Any]:
    """The generated flags the user gave: ``{dotted path: value}``."""
    return {k[len(_PREFIX) :]: v for k, v in vars(args).items() if k.startswith(_PREFIX) and v is not None}
