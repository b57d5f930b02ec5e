"""Dataclass configs <-> dicts: nested types, tuples, optional fields, errors that name the path."""

from dataclasses import dataclass, field
from typing import Literal

import pytest

from waa.config_codec import ConfigError, from_dict, set_path, to_dict


@dataclass(frozen=True)
class Inner:
    size: int = 3
    kind: Literal["a", "b"] = "a"
    weights: tuple[float, ...] = (1.0, 2.0)

    def __post_init__(self) -> None:
        if self.size < 1:
            raise ValueError(f"size must be >= 1, got {self.size}")


@dataclass(frozen=True)
class Outer:
    name: str = "x"
    scale: float | None = None
    inner: Inner = field(default_factory=Inner)
    tags: dict[str, int] = field(default_factory=dict)


def test_round_trip_keeps_types():
    """Tuples, optionals, literals and nested classes come back equal."""
    o = Outer("y", 2.0, Inner(5, "b", (0.5,)), {"k": 1})
    assert from_dict(Outer, to_dict(o)) == o and to_dict(o)["inner"]["weights"] == [0.5]


@pytest.mark.parametrize(
    ("data", "match"),
    [
        ({"inner": {"size": 0}}, r"^inner: size must be >= 1, got 0$"),
        ({"inner": {"kind": "c"}}, r"inner\.kind: must be one of 'a', 'b'"),
        ({"scale": "big"}, r"scale: expected a number"),
        ({"inner": {"size": True}}, r"inner\.size: expected an integer"),
        ({"nme": "z"}, r"unknown field\(s\) nme"),
        ({"inner": [1]}, r"inner: expected a mapping"),
    ],
)
def test_errors_name_the_field(data, match):
    """A wrong value or key is a ConfigError starting with its dotted path."""
    with pytest.raises(ConfigError, match=match):
        from_dict(Outer, data)


def test_set_path_creates_mappings():
    """Dotted paths set nested values, creating the mappings on the way."""
    d: dict = {}
    set_path(d, "inner.size", 4)
    assert from_dict(Outer, d).inner.size == 4
