"""Flags generated from config fields: types, defaults, inverted booleans, only given flags override."""

import argparse
import re
from dataclasses import dataclass, field
from typing import Any

import pytest

from waa.config_codec import ConfigError
from waa.config_flags import FloatArg, IntArg, PathArg, add_flags, check_flags, flag, flag_overrides


@dataclass(frozen=True)
class Sub:
    turns: int = field(default=50, metadata=flag("--turns", "turn budget"))
    offset: float = field(default=0.0, metadata=flag("--offset", "may be negative", type=FloatArg()))
    untouched: float = 1.0

    def __post_init__(self) -> None:
        if self.turns < 1:
            raise ValueError(f"turns must be >= 1, got {self.turns}")


@dataclass(frozen=True)
class Top:
    task: str = field(default="", metadata=flag("task", "the task", True, nargs="?"))
    finish: bool = field(default=True, metadata=flag("--no-finish", "no finish", invert=True))
    options: dict[str, Any] = field(default_factory=dict, metadata=flag("--opt", "KEY=VALUE", action="append"))
    seed: int = field(default=0, metadata=flag("--seed", "a seed"))
    sub: Sub = field(default_factory=Sub)


def parser(skip=()) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(exit_on_error=False)
    add_flags(p, Top, skip=skip)
    return p


def parse(argv, skip=()):
    return flag_overrides(parser(skip).parse_args(argv))


def test_only_given_flags_become_overrides():
    """Absent flags are not overrides; given ones map to dotted paths with the annotated type."""
    assert parse([]) == {}
    assert parse(["lift", "--turns", "7", "--no-finish"]) == {"task": "lift", "sub.turns": 7, "finish": False}


def test_skip_leaves_out_a_whole_section():
    """A skipped path and everything under it declares no flag."""
    p = argparse.ArgumentParser()
    add_flags(p, Top, skip=("sub",))
    assert "--turns" not in p.format_help()


def test_a_mapping_field_collects_key_value_flags_and_refuses_others():
    """`--opt a=1 --opt b=x` is {"a": 1, "b": "x"} (JSON values); `--opt a` is refused when parsed."""
    assert parse(["--opt", "a=1", "--opt", "b=x", "--opt", "a=[2]"]) == {"options": {"a": [2], "b": "x"}}
    with pytest.raises(argparse.ArgumentError, match="expected key=value"):
        parser().parse_args(["--opt", "a"])


def test_numbers_that_do_not_parse_or_are_not_finite_are_refused_when_parsed():
    """An integer flag refuses 1.5, a number flag refuses nan; both say what they expect."""
    with pytest.raises(argparse.ArgumentError, match=re.escape("expected an integer, got '1.5'")):
        parser().parse_args(["--turns", "1.5"])
    with pytest.raises(argparse.ArgumentError, match=re.escape("expected a number, got 'nan'")):
        parser().parse_args(["--offset", "nan"])


def test_check_flags_names_the_flag_the_class_refuses_and_refuses_negative_numbers():
    """The holding class's refusal comes back in the flag's terms; a negative number is refused unless typed."""
    with pytest.raises(ConfigError, match=re.escape("--turns 0: turns must be >= 1, got 0")):
        check_flags(Top, parse(["--turns", "0"]))
    with pytest.raises(ConfigError, match=re.escape("--seed -1: must be >= 0, got -1")):
        check_flags(Top, parse(["--seed", "-1"]))
    check_flags(Top, parse(["--offset", "-0.5", "--turns", "3"]))  # a field typed on its own may be negative


def test_typed_values_say_what_was_given_and_what_is_accepted(tmp_path):
    """Bounds and path kinds are checked when parsed, each refusal naming the value and what is accepted."""
    with pytest.raises(argparse.ArgumentTypeError, match=re.escape("expected an integer in [0, 65535], got '-1'")):
        IntArg(0, 65535)("-1")
    assert IntArg(1, also=(-1,))("-1") == -1
    with pytest.raises(argparse.ArgumentTypeError, match=re.escape("expected a number > 0, got '0'")):
        FloatArg(0, lo_open=True)("0")
    (tmp_path / "f.txt").write_text("x")
    with pytest.raises(argparse.ArgumentTypeError, match="does not exist"):
        PathArg("dir")(str(tmp_path / "nope"))
    with pytest.raises(argparse.ArgumentTypeError, match="is a file, not a folder"):
        PathArg("dir", output=True)(str(tmp_path / "f.txt"))
    with pytest.raises(argparse.ArgumentTypeError, match=re.escape("is not a .json / .yaml file")):
        PathArg("file", suffixes=(".json", ".yaml"))(str(tmp_path / "f.txt"))
    assert PathArg("dir", specials=("seed",))("seed") == "seed"
