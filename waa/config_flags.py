"""Command-line flags generated from config dataclasses: one source for files and flags.

A config field becomes a flag by its metadata::

    max_turns: int = field(default=50, metadata=flag("--max-turns", "main-agent turn budget"))

:func:`add_flags` walks a config class (and its nested config classes) and declares every
such field on an ``argparse`` parser, with the type from the annotation and the default from
the dataclass; :func:`flag_overrides` returns the flags the user actually gave, as dotted
paths (``harness.control.max_turns``) to merge over a config file. Values are then checked
by the config classes themselves (see :mod:`waa.config_codec`), so a flag and a file entry
are validated by the same code; :func:`check_flags` reports such a refusal in the flag's terms.

The typed flag values (:class:`IntArg`, :class:`FloatArg`, :class:`PathArg`, :class:`LookupArg` ...)
are argparse ``type=`` callables for every command, generated or hand-written: each refuses a bad
value when it is parsed, saying what was given and what is accepted.
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import ipaddress
import json
import math
import re
import types
import typing
from collections.abc import Callable
from pathlib import Path
from typing import Any

from waa.config_codec import ConfigError, field_types, from_dict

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


# ---------------------------------------------------------------------------------------------------------------
# Typed flag values. Each is an argparse ``type=``: it turns the text into the value or refuses it with
# ``argparse.ArgumentTypeError`` saying what was given and what is accepted, so argparse prints one
# ``waa CMD: error: argument --flag: ...`` line before any work starts. Their attributes (bounds, path
# kind) are public so that the generated CLI test can derive bad values from the flag tables.


class ArgType:
    """Base of the typed flag values: ``__call__(text)`` returns the value or refuses the text."""

    #: What the flag accepts, for the error message and ``--help``.
    accepts: str = "a value"

    def __call__(self, text: str) -> Any:
        raise NotImplementedError

    def refuse(self, text: str, why: str | None = None) -> argparse.ArgumentTypeError:
        """The error for ``text``: ``expected <accepts>, got 'text'`` (or ``why``)."""
        return argparse.ArgumentTypeError(why or f"expected {self.accepts}, got {text!r}")

    def __repr__(self) -> str:  # argparse names the type in some messages
        return self.accepts


class IntArg(ArgType):
    """An integer in ``[lo, hi]`` (either bound may be ``None``), one of ``also`` (``-1``: no limit), or a
    named preset (``presets``: ``{"paper": 1024}`` lets ``--panel-size paper`` stand for 1024)."""

    def __init__(
        self,
        lo: int | None = None,
        hi: int | None = None,
        also: tuple[int, ...] = (),
        presets: dict[str, int] | None = None,
    ) -> None:
        self.lo, self.hi, self.also, self.presets = lo, hi, also, dict(presets or {})
        self.accepts = "an integer" + _bounds_text(lo, hi, False, False)
        if also:
            self.accepts = f"{' or '.join(map(str, also))} or {self.accepts}"
        if self.presets:
            self.accepts += " or " + ", ".join(f"{k} ({v})" for k, v in self.presets.items())

    def __call__(self, text: str) -> int:
        if text.strip() in self.presets:
            return self.presets[text.strip()]
        try:
            value = int(text.strip())
        except ValueError:
            raise self.refuse(text) from None
        if value in self.also:
            return value
        if (self.lo is not None and value < self.lo) or (self.hi is not None and value > self.hi):
            raise self.refuse(text)
        return value


class FloatArg(ArgType):
    """A finite number in ``[lo, hi]``; ``lo_open`` / ``hi_open`` exclude the bound."""

    def __init__(
        self, lo: float | None = None, hi: float | None = None, lo_open: bool = False, hi_open: bool = False
    ) -> None:
        self.lo, self.hi, self.lo_open, self.hi_open = lo, hi, lo_open, hi_open
        self.accepts = "a number" + _bounds_text(lo, hi, lo_open, hi_open)

    def __call__(self, text: str) -> float:
        try:
            value = float(text.strip())
        except ValueError:
            raise self.refuse(text) from None
        if not math.isfinite(value):
            raise self.refuse(text)
        lo, hi = self.lo, self.hi
        if lo is not None and (value < lo or (self.lo_open and value == lo)):
            raise self.refuse(text)
        if hi is not None and (value > hi or (self.hi_open and value == hi)):
            raise self.refuse(text)
        return value


def _bounds_text(lo: float | None, hi: float | None, lo_open: bool, hi_open: bool) -> str:
    if lo is not None and hi is not None:
        return f" in {'(' if lo_open else '['}{lo:g}, {hi:g}{')' if hi_open else ']'}"
    if lo is not None:
        return f" {'>' if lo_open else '>='} {lo:g}"
    if hi is not None:
        return f" {'<' if hi_open else '<='} {hi:g}"
    return ""


PathKind = typing.Literal["file", "dir", "any"]


class PathArg(ArgType):
    """A path: an input that must exist (a file, a folder, or either), or an output that can be written.

    Args:
        kind: ``file``, ``dir`` or ``any`` (an input folder, or a file with one of ``suffixes``).
        output: The command writes here: the path may be absent, but must not be of the other kind
            (a folder where a file goes, a file where a folder goes, or under a file).
        suffixes: File suffixes an input ``file`` / ``any`` path must have (``()``: any).
        specials: Words accepted as they are instead of a path (``seed``, ``none``).
        what: What the path is, for the message (``an episode folder``).
        versioned: Also accept ``PATH@VERSION`` for an existing ``PATH`` (a skill library's frozen
            version; the version itself is checked when the library is read).
    """

    def __init__(
        self,
        kind: PathKind,
        output: bool = False,
        suffixes: tuple[str, ...] = (),
        specials: tuple[str, ...] = (),
        what: str = "",
        versioned: bool = False,
    ) -> None:
        self.kind, self.output, self.suffixes, self.specials = kind, output, suffixes, specials
        self.versioned = versioned
        noun = {"file": "a file", "dir": "a folder", "any": "a folder or a file"}[kind]
        if suffixes:
            noun += f" ({' / '.join(suffixes)})"
        self.accepts = what or (f"{noun} to write" if output else f"an existing {noun.removeprefix('a ')}")
        if specials and not what:
            self.accepts += f", or {' / '.join(specials)}"

    def __call__(self, text: str) -> str:
        if text in self.specials:
            return text
        if not text.strip():
            raise self.refuse(text)
        p = Path(text).expanduser()
        base, at, version = text.rpartition("@")
        if self.versioned and at and base and version and not p.exists():
            p = Path(base).expanduser()
        if self.output:
            self._check_output(text, p)
        else:
            self._check_input(text, p)
        return text

    def _check_input(self, text: str, p: Path) -> None:
        if not p.exists():
            raise self.refuse(text, f"{text} does not exist (expected {self.accepts})")
        if self.kind == "dir" and not p.is_dir():
            raise self.refuse(text, f"{text} is not a folder (expected {self.accepts})")
        if self.kind == "file" and not p.is_file():
            raise self.refuse(text, f"{text} is not a file (expected {self.accepts})")
        if p.is_file() and self.suffixes and p.suffix.lower() not in self.suffixes:
            raise self.refuse(text, f"{text} is not a {' / '.join(self.suffixes)} file (expected {self.accepts})")

    def _check_output(self, text: str, p: Path) -> None:
        if self.kind == "dir" and p.exists() and not p.is_dir():
            raise self.refuse(text, f"{text} is a file, not a folder (expected {self.accepts})")
        if self.kind == "file" and p.is_dir():
            raise self.refuse(text, f"{text} is a folder, not a file (expected {self.accepts})")
        for parent in p.absolute().parents:
            if parent.exists():
                if not parent.is_dir():
                    raise self.refuse(text, f"{text}: {parent} is a file, not a folder")
                break


def key_value(text: str) -> tuple[str, Any]:
    """``"temperature=0.2"`` -> ``("temperature", 0.2)``: the value is JSON when it parses, else the text.

    Raises:
        ValueError: Without ``=`` or with an empty key.
    """
    key, sep, raw = text.partition("=")
    key = key.strip()
    if not sep or not key:
        raise ValueError(
            f"expected key=value (the value read as JSON when it parses, e.g. temperature=0.2), got {text!r}"
        )
    try:
        return key, json.loads(raw)
    except ValueError:
        return key, raw


class KeyValueArg(ArgType):
    """``KEY=VALUE`` (see :func:`key_value`); a repeated flag of this type collects a mapping."""

    accepts = "key=value"

    def __call__(self, text: str) -> tuple[str, Any]:
        try:
            return key_value(text)
        except ValueError as e:
            raise self.refuse(text, str(e)) from None


class _CollectKeyValues(argparse.Action):
    """``--opt a=1 --opt b=2`` -> ``{"a": 1, "b": 2}`` (a later key wins)."""

    def __call__(self, parser: Any, namespace: argparse.Namespace, values: Any, option_string: Any = None) -> None:
        collected = dict(getattr(namespace, self.dest, None) or {})
        key, value = values
        collected[key] = value
        setattr(namespace, self.dest, collected)


_URL = re.compile(r"https?://[^\s/:?#]+(:\d{1,5})?(/\S*)?", re.IGNORECASE)
_ENV_VAR = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")
_HOST_LABEL = re.compile(r"(?!-)[A-Za-z0-9-]{1,63}(?<!-)")


class PatternArg(ArgType):
    """Text matching a pattern: a URL, an environment variable's name, a file-name-safe name."""

    def __init__(self, pattern: re.Pattern[str], accepts: str) -> None:
        self.pattern, self.accepts = pattern, accepts

    def __call__(self, text: str) -> str:
        if not self.pattern.fullmatch(text):
            raise self.refuse(text)
        return text


def url_arg() -> PatternArg:
    """An ``http://`` or ``https://`` URL (an OpenAI-compatible endpoint)."""
    return PatternArg(_URL, "an http:// or https:// URL, e.g. http://127.0.0.1:8000/v1")


def env_var_arg() -> PatternArg:
    """The name of an environment variable (letters, digits, '_'; not starting with a digit)."""
    return PatternArg(_ENV_VAR, "an environment variable's name, e.g. WAA_API_KEY")


def name_arg() -> PatternArg:
    """A name that is safe as a file name (letters, digits, '.', '_', '-'; no '/')."""
    return PatternArg(_NAME, "a name of letters, digits, '.', '_' or '-' (no '/' or spaces)")


class HostArg(ArgType):
    """An IP address or a host name (its syntax; it is resolved when the server binds)."""

    accepts = "an IP address or a host name, e.g. 127.0.0.1"

    def __call__(self, text: str) -> str:
        try:
            ipaddress.ip_address(text)
            return text
        except ValueError:
            pass
        labels = text.rstrip(".").split(".")
        if not text or len(text) > 253 or not all(_HOST_LABEL.fullmatch(label) for label in labels):
            raise self.refuse(text)
        return text


class LookupArg(ArgType):
    """A name looked up when the flag is parsed (a registry entry, an importable module).

    Args:
        lookup: ``text -> value``; raises ``ValueError`` / ``LookupError`` (e.g. a registry's
            unknown-name error, which lists the valid names) to refuse the text.
        accepts: What is accepted, for ``--help``.
    """

    def __init__(self, lookup: Callable[[str], Any], accepts: str) -> None:
        self.lookup, self.accepts = lookup, accepts

    def __call__(self, text: str) -> Any:
        try:
            return self.lookup(text)
        except (ValueError, LookupError) as e:
            msg = e.args[0] if type(e).__str__ is KeyError.__str__ and e.args else str(e)
            raise self.refuse(text, str(msg)) from None


def importable_module(name: str) -> str:
    """``name`` when a module of that name can be imported (it is not imported here).

    Raises:
        ValueError: When no such module is found.
    """
    try:
        found = importlib.util.find_spec(name) is not None
    except (ImportError, ValueError):  # a missing parent package, or an empty / relative name
        found = False
    if not found:
        raise ValueError(f"no module named {name!r} can be imported (is it on PYTHONPATH?)")
    return name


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


def _value_type(inner: Any) -> Any:
    """The parse-time type of a field's flag that declares none: a number (its bounds are checked by
    :func:`check_flags`), a ``KEY=VALUE`` mapping, or text."""
    if inner is int:
        return IntArg()
    if inner is float:
        return FloatArg()
    if typing.get_origin(inner) is dict or inner is dict:
        return KeyValueArg()
    return str


def add_flags(parser: argparse.ArgumentParser | Any, cls: type, prefix: str = "", skip: tuple[str, ...] = ()) -> None:
    """Declare every flagged field of ``cls`` (recursively) on ``parser``.

    A number that does not parse (or is not finite) is refused at parse time, as is a ``dict`` field's
    ``KEY=VALUE`` without ``=`` (the repeated flag collects a mapping); a field's own ``type=`` (in its
    :func:`flag` metadata) replaces these. What the config classes check is checked by
    :func:`check_flags` once the flags are parsed.

    Args:
        parser: A parser or argument group.
        cls: The config dataclass.
        prefix: Dotted path of ``cls`` inside the document (``harness.control``).
        skip: Dotted paths (and everything under them) to leave out: what a command does not use.
    """
    hints = field_types(cls)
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
            kw: dict[str, Any] = {"type": _value_type(inner), "metavar": f.name.upper()}
            if isinstance(kw["type"], KeyValueArg):
                spec.pop("action", None)  # the mapping is collected by our own action, not as a list
                kw.update(action=_CollectKeyValues, metavar="KEY=VALUE")
            kw.update(spec)
            parser.add_argument(
                name, dest=dest, default=argparse.SUPPRESS, help=help_text + _default_text(default), **kw
            )


def flag_overrides(args: argparse.Namespace) -> dict[str, Any]:
    """The generated flags the user gave: ``{dotted path: value}``."""
    return {k[len(_PREFIX) :]: v for k, v in vars(args).items() if k.startswith(_PREFIX) and v is not None}


def field_of(cls: type, path: str) -> tuple[type, dataclasses.Field[Any]]:
    """The dataclass holding the field at dotted ``path`` of ``cls``, and that field."""
    owner = cls
    *parents, leaf = path.split(".")
    for part in parents:
        owner = _scalar(field_types(owner)[part])
    by_name = {f.name: f for f in dataclasses.fields(owner)}
    if leaf not in by_name:
        raise KeyError(f"{cls.__name__} has no field {path!r}")
    return owner, by_name[leaf]


def flag_name(cls: type, path: str) -> str:
    """The flag of the field at dotted ``path`` (``harness.control.max_turns`` -> ``--max-turns``)."""
    _, f = field_of(cls, path)
    spec = f.metadata.get("flag") or {}
    return spec.get("name", path)


def check_flags(cls: type, overrides: dict[str, Any]) -> None:
    """Check each given flag's value with the config class that holds its field.

    The class is built with that one value (its other fields at their defaults), so a value it
    refuses is reported in the flag's terms — ``--max-turns 0: max_turns must be >= 1, got 0`` —
    before any document is put together (whose own checks cover what only a combination refuses).
    A number the class accepts must still not be negative unless the field's flag declares its own
    ``type=``: every numeric setting of a document is a count, a size, a duration, a price or an index.

    Raises:
        ConfigError: For the first refused value, naming the flag and the value.
    """
    for path, value in overrides.items():
        owner, f = field_of(cls, path)
        name = flag_name(cls, path)
        shown = ", ".join(f"{k}={v}" for k, v in value.items()) if isinstance(value, dict) else str(value)
        try:
            from_dict(owner, {f.name: value})
        except ConfigError as e:
            msg = str(e)
            raise ConfigError(msg if msg.startswith(name) else f"{name} {shown}: {msg}") from None
        declared = "type" in (f.metadata.get("flag") or {})
        if not declared and isinstance(value, int | float) and not isinstance(value, bool) and value < 0:
            raise ConfigError(f"{name} {shown}: must be >= 0, got {shown}")
