"""Flags generated from config fields: types, defaults, inverted booleans, only given flags override."""

import argparse
from dataclasses import dataclass, field

from waa.config_flags import add_flags, flag, flag_overrides


@dataclass(frozen=True)
class Sub:
    turns: int = field(default=50, metadata=flag("--turns", "turn budget"))
    untouched: float = 1.0


@dataclass(frozen=True)
class Top:
    task: str = field(default="", metadata=flag("task", "the task", True, nargs="?"))
    finish: bool = field(default=True, metadata=flag("--no-finish", "no finish", invert=True))
    sub: Sub = field(default_factory=Sub)


def parse(argv, skip=()):
    p = argparse.ArgumentParser()
    add_flags(p, Top, skip=skip)
    return flag_overrides(p.parse_args(argv))


def test_only_given_flags_become_overrides():
    """Absent flags are not overrides; given ones map to dotted paths with the annotated type."""
    assert parse([]) == {}
    assert parse(["lift", "--turns", "7", "--no-finish"]) == {"task": "lift", "sub.turns": 7, "finish": False}


def test_skip_leaves_out_a_whole_section():
    """A skipped path and everything under it declares no flag."""
    p = argparse.ArgumentParser()
    add_flags(p, Top, skip=("sub",))
    assert "--turns" not in p.format_help()
