"""Declaring a tool's arguments once: a dataclass field per argument, its bounds in metadata.

A tool's arguments are a frozen dataclass. Each field's Python type gives the JSON type
(``str``, ``bool``, ``float``, ``int``, ``list[float]``, ``list[str]``, ``Literal[...]`` for an
enum; ``X | None = None`` marks an optional argument) and :func:`arg` attaches the rest
(description, bounds, lengths, reference kind). :func:`arg_specs` turns the dataclass into
:class:`ArgSpec` records from which the JSON schema, the validator and the GUI are derived.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from dataclasses import dataclass, field
from typing import Any, Literal

from waa.tools.errors import ToolDefinitionError

_META_KEY = "waa_arg"

#: JSON kinds an argument can have.
ArgKind = Literal["string", "boolean", "number", "integer", "enum", "number_array", "string_array"]


@dataclass(frozen=True)
class ArgSpec:
    """Everything known about one argument of a tool.

    Attributes:
        name: Argument name as the model sends it.
        kind: JSON kind (see :data:`ArgKind`).
        description: What the argument means, for the model and the GUI.
        required: Whether the call must include it.
        minimum, maximum: Bounds of a number or of every element of a number array.
        item_bounds: Per-element ``(lo, hi)`` bounds of a number array (tighter than min/max).
        length: Exact length of a number array.
        max_items: Largest length of a string array.
        min_chars, max_chars: Length bounds of a string or of every element of a string array.
        choices: Allowed values of an enum.
        ref_kind: Workspace reference kind (``region``, ``point``, ``seed``, ``action``) the
            string must name, checked against the references registry at dispatch.
    """

    name: str
    kind: ArgKind
    description: str
    required: bool
    minimum: float | None = None
    maximum: float | None = None
    item_bounds: tuple[tuple[float, float], ...] | None = None
    length: int | None = None
    max_items: int | None = None
    min_chars: int | None = None
    max_chars: int | None = None
    choices: tuple[str, ...] | None = None
    ref_kind: str | None = None

    def type_label(self) -> str:
        """Short type label used in signatures, e.g. ``number[3]`` or ``horizontal|vertical``."""
        if self.kind == "number_array":
            return f"number[{self.length}]" if self.length else "number[]"
        if self.kind == "string_array":
            return "string[]"
        if self.kind == "enum":
            return "|".join(self.choices or ())
        return {"boolean": "bool"}.get(self.kind, self.kind)


def arg(
    description: str,
    *,
    optional: bool = False,
    minimum: float | None = None,
    maximum: float | None = None,
    item_bounds: tuple[tuple[float, float], ...] | None = None,
    length: int | None = None,
    max_items: int | None = None,
    min_chars: int | None = None,
    max_chars: int | None = None,
    ref: str | None = None,
) -> Any:
    """A dataclass field carrying an argument's description and bounds.

    Args:
        description: Meaning of the argument, in words a pilot acts on.
        optional: If true the field defaults to ``None`` (the argument may be omitted).
        minimum, maximum, item_bounds, length, max_items, min_chars, max_chars: See :class:`ArgSpec`.
        ref: Workspace reference kind the value must name.
    """
    meta = {
        "description": description,
        "minimum": minimum,
        "maximum": maximum,
        "item_bounds": item_bounds,
        "length": length,
        "max_items": max_items,
        "min_chars": min_chars,
        "max_chars": max_chars,
        "ref_kind": ref,
    }
    if optional:
        return field(default=None, metadata={_META_KEY: meta})
    return field(metadata={_META_KEY: meta})


def _kind_of(tp: Any, owner: str) -> tuple[ArgKind, tuple[str, ...] | None, bool]:
    """Map a field annotation to (kind, enum choices, optional)."""
    optional = False
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        members = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(members) != 1:
            raise ToolDefinitionError(f"{owner}: only `X | None` unions are supported, got {tp!r}")
        optional, tp, origin = True, members[0], typing.get_origin(members[0])
    if origin is Literal:
        choices = typing.get_args(tp)
        if not all(isinstance(c, str) for c in choices):
            raise ToolDefinitionError(f"{owner}: enum choices must be strings, got {choices!r}")
        return "enum", tuple(choices), optional
    if origin is list:
        (item,) = typing.get_args(tp)
        if item is float:
            return "number_array", None, optional
        if item is str:
            return "string_array", None, optional
        raise ToolDefinitionError(f"{owner}: unsupported list element type {item!r}")
    simple = {str: "string", bool: "boolean", float: "number", int: "integer"}
    if tp in simple:
        return simple[tp], None, optional
    raise ToolDefinitionError(f"{owner}: unsupported argument type {tp!r}")


def arg_specs(args_type: type, overrides: dict[str, dict[str, Any]] | None = None) -> tuple[ArgSpec, ...]:
    """The :class:`ArgSpec` of every field of an arguments dataclass, in declaration order.

    Args:
        args_type: A dataclass whose fields were declared with :func:`arg`.
        overrides: Per-argument replacements of metadata (bounds that come from configuration).

    Raises:
        ToolDefinitionError: If the class is not such a dataclass or a field is malformed.
    """
    if not dataclasses.is_dataclass(args_type):
        raise ToolDefinitionError(f"{args_type!r} is not a dataclass")
    overrides = dict(overrides or {})
    hints = typing.get_type_hints(args_type)
    specs = []
    for f in dataclasses.fields(args_type):
        owner = f"{args_type.__name__}.{f.name}"
        if _META_KEY not in f.metadata:
            raise ToolDefinitionError(f"{owner}: declare the field with waa.tools.fields.arg()")
        meta = dict(f.metadata[_META_KEY])
        meta.update(overrides.pop(f.name, {}))
        kind, choices, optional = _kind_of(hints[f.name], owner)
        has_default = f.default is not dataclasses.MISSING
        if optional != has_default:
            raise ToolDefinitionError(f"{owner}: an optional argument is typed `X | None` and defaults to None")
        specs.append(ArgSpec(name=f.name, kind=kind, required=not optional, choices=choices, **meta))
    if overrides:
        raise ToolDefinitionError(f"{args_type.__name__}: overrides for unknown arguments {sorted(overrides)}")
    return tuple(specs)
