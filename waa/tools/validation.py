"""Checking a call's raw JSON arguments against a tool's :class:`ArgSpec` list.

Every problem becomes one sentence naming the argument, what was given and what is allowed,
so a pilot can correct its next call. All problems of a call are reported together.
"""

from __future__ import annotations

import difflib
import json
import math
from collections.abc import Mapping, Sequence
from typing import Any

from waa.tools.fields import ArgSpec


def describe_value(value: Any, limit: int = 60) -> str:
    """A short JSON-flavoured description of a value, e.g. ``a string 'abc'`` or ``an array of 2 [1, 2]``."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return f"a boolean {'true' if value else 'false'}"
    if isinstance(value, int | float):
        return f"a number {value!r}"
    if isinstance(value, str):
        text = value if len(value) <= limit else value[: limit - 3] + "..."
        return f"a string {text!r}" + (f" ({len(value)} characters)" if len(value) > limit else "")
    if isinstance(value, list | tuple):
        try:
            text = json.dumps(list(value), default=str)
        except (TypeError, ValueError):
            text = str(list(value))
        if len(text) > limit:
            text = text[: limit - 3] + "..."
        return f"an array of {len(value)} {text}"
    if isinstance(value, Mapping):
        return f"an object with keys {sorted(map(str, value))}"
    return f"{type(value).__name__} {value!r}"[:limit]


def signature(tool: str, specs: Sequence[ArgSpec]) -> str:
    """``name(arg: type, opt?: type)`` as in the paper's function list."""
    parts = [f"{s.name}{'' if s.required else '?'}: {s.type_label()}" for s in specs]
    return f"{tool}({', '.join(parts)})"


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _range_text(lo: float | None, hi: float | None) -> str:
    if lo is not None and hi is not None:
        return f"between {lo:g} and {hi:g}"
    if lo is not None:
        return f"at least {lo:g}"
    return f"at most {hi:g}"


def _check_number(name: str, v: Any, lo: float | None, hi: float | None, integer: bool = False) -> str | None:
    what = "an integer" if integer else "a number"
    if not _is_number(v) or (integer and not float(v).is_integer()):
        return f"'{name}' must be {what}, got {describe_value(v)}"
    if not math.isfinite(v):
        return f"'{name}' must be a finite number, got {v!r}"
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        return f"'{name}' must be {_range_text(lo, hi)}, got {v:g}"
    return None


def _check_string(name: str, v: Any, spec: ArgSpec) -> str | None:
    if not isinstance(v, str):
        return f"'{name}' must be a string, got {describe_value(v)}"
    if spec.min_chars and len(v.strip()) < spec.min_chars:
        return f"'{name}' must not be empty"
    if spec.max_chars is not None and len(v) > spec.max_chars:
        return f"'{name}' must be at most {spec.max_chars} characters, got {len(v)}"
    return None


def check_value(spec: ArgSpec, v: Any) -> tuple[list[str], Any]:
    """Problems of one present argument and its normalised value (ints → floats in number arrays)."""
    name = spec.name
    if spec.kind == "boolean":
        if not isinstance(v, bool):
            return [f"'{name}' must be a boolean (true or false), got {describe_value(v)}"], v
        return [], v
    if spec.kind in ("number", "integer"):
        err = _check_number(name, v, spec.minimum, spec.maximum, spec.kind == "integer")
        if err:
            return [err], v
        return [], int(v) if spec.kind == "integer" else float(v)
    if spec.kind == "string":
        err = _check_string(name, v, spec)
        return ([err] if err else []), v
    if spec.kind == "enum":
        choices = spec.choices or ()
        if not isinstance(v, str) or v not in choices:
            return [f"'{name}' must be one of {', '.join(choices)}, got {describe_value(v)}"], v
        return [], v
    if not isinstance(v, list | tuple):
        want = f"an array of {spec.length} numbers" if spec.kind == "number_array" else "an array of strings"
        return [f"'{name}' must be {want}, got {describe_value(v)}"], v
    if spec.kind == "number_array":
        return _check_number_array(spec, list(v))
    problems = []
    if spec.max_items is not None and len(v) > spec.max_items:
        problems.append(f"'{name}' may hold at most {spec.max_items} items, got {len(v)}")
    for i, item in enumerate(v):
        err = _check_string(f"{name}[{i}]", item, spec)
        if err:
            problems.append(err)
    return problems, list(v)


def _check_number_array(spec: ArgSpec, v: list[Any]) -> tuple[list[str], Any]:
    name = spec.name
    if spec.length is not None and len(v) != spec.length:
        return [f"'{name}' must be an array of {spec.length} numbers, got {describe_value(v)}"], v
    problems = []
    for i, item in enumerate(v):
        lo, hi = spec.item_bounds[i] if spec.item_bounds else (spec.minimum, spec.maximum)
        err = _check_number(f"{name}[{i}]", item, lo, hi)
        if err:
            problems.append(err)
    if problems:
        return problems, v
    return [], [float(x) for x in v]


def check_arguments(specs: Sequence[ArgSpec], raw: Mapping[str, Any]) -> tuple[list[str], dict[str, Any]]:
    """All problems of a call's arguments, and the normalised values of the valid ones.

    ``null`` for an optional argument counts as omitted; for a required one it is missing.
    """
    by_name = {s.name: s for s in specs}
    problems: list[str] = []
    for key in raw:
        if key not in by_name:
            hint = difflib.get_close_matches(str(key), list(by_name), n=1)
            takes = ", ".join(by_name) if by_name else "no arguments"
            extra = f" (did you mean '{hint[0]}'?)" if hint else ""
            problems.append(f"unknown argument '{key}'{extra}; the tool takes {takes}")
    values: dict[str, Any] = {}
    for spec in specs:
        v = raw.get(spec.name)
        if v is None:
            if spec.required:
                problems.append(f"'{spec.name}' is required ({spec.type_label()})")
            continue
        errs, norm = check_value(spec, v)
        problems.extend(errs)
        if not errs:
            values[spec.name] = norm
    return problems, values
