"""How numbers appear in feedback text."""

from __future__ import annotations

from collections.abc import Iterable


def fmt_vec(v: Iterable[float]) -> str:
    """A vector in metres as ``[x.xxx, y.yyy, z.zzz]`` (millimetre resolution)."""
    return "[" + ", ".join(f"{float(c):.3f}" for c in v) + "]"
