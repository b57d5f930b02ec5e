"""JSON schema of a tool's arguments, generated from its :class:`~waa.tools.fields.ArgSpec` list.

The schema uses only the widely supported subset of JSON Schema (type, description, enum,
minimum/maximum, minItems/maxItems, minLength/maxLength, required, additionalProperties)
so that OpenAI-compatible endpoints (OpenAI, Gemini, vLLM, Ollama) accept it. Rules the
subset cannot express (per-component bounds, quaternion norm) are stated in the description
and enforced by the validator.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from waa.tools.fields import ArgSpec


def _fmt(x: float) -> str:
    return f"{x:g}"


def _bounds_note(spec: ArgSpec) -> str:
    """Human-readable bounds appended to the description (models read descriptions, not keywords)."""
    notes = []
    if spec.item_bounds:
        parts = [f"[{_fmt(lo)}, {_fmt(hi)}]" for lo, hi in spec.item_bounds]
        notes.append("component bounds " + ", ".join(parts))
    elif spec.minimum is not None and spec.maximum is not None:
        notes.append(f"range [{_fmt(spec.minimum)}, {_fmt(spec.maximum)}]")
    if spec.kind == "string_array" and spec.max_items is not None:
        notes.append(f"at most {spec.max_items} items")
    if spec.max_chars is not None:
        each = "each " if spec.kind == "string_array" else ""
        notes.append(f"{each}at most {spec.max_chars} characters")
    return f" ({'; '.join(notes)})" if notes else ""


def property_schema(spec: ArgSpec) -> dict[str, Any]:
    """JSON schema of one argument."""
    desc = spec.description + _bounds_note(spec)
    if spec.kind == "enum":
        return {"type": "string", "enum": list(spec.choices or ()), "description": desc}
    if spec.kind in ("number", "integer"):
        out: dict[str, Any] = {"type": spec.kind, "description": desc}
        if spec.minimum is not None:
            out["minimum"] = spec.minimum
        if spec.maximum is not None:
            out["maximum"] = spec.maximum
        return out
    if spec.kind == "boolean":
        return {"type": "boolean", "description": desc}
    if spec.kind == "string":
        out = {"type": "string", "description": desc}
        if spec.min_chars is not None:
            out["minLength"] = spec.min_chars
        if spec.max_chars is not None:
            out["maxLength"] = spec.max_chars
        return out
    if spec.kind == "number_array":
        item: dict[str, Any] = {"type": "number"}
        lo, hi = spec.minimum, spec.maximum
        if spec.item_bounds:  # the loosest envelope; exact per-component bounds are validated
            lo = min(b[0] for b in spec.item_bounds)
            hi = max(b[1] for b in spec.item_bounds)
        if lo is not None:
            item["minimum"] = lo
        if hi is not None:
            item["maximum"] = hi
        out = {"type": "array", "items": item, "description": desc}
        if spec.length is not None:
            out["minItems"] = out["maxItems"] = spec.length
        return out
    # string_array
    item = {"type": "string"}
    if spec.max_chars is not None:
        item["maxLength"] = spec.max_chars
    out = {"type": "array", "items": item, "description": desc}
    if spec.max_items is not None:
        out["maxItems"] = spec.max_items
    return out


def parameters_schema(specs: Sequence[ArgSpec]) -> dict[str, Any]:
    """The ``parameters`` object of a function definition (a JSON-schema object)."""
    out: dict[str, Any] = {
        "type": "object",
        "properties": {s.name: property_schema(s) for s in specs},
        "additionalProperties": False,
    }
    required = [s.name for s in specs if s.required]
    if required:
        out["required"] = required
    return out
