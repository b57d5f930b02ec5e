"""The simulator's names in a feedback's data: what the scripted expert tells things apart by.

The expert plays the same tools as any pilot, but as the privileged demonstrator it reads the
simulator names that a privileged backend puts in the data, under
:data:`~waa.perception.grounding.sim_names.PRIVILEGED_KEY` (the messages say them in words only): which
object a detection found (``akita_black_bowl_2``), the instances it saw, the candidates of a
failed one. A non-privileged backend's own ``label`` (made from the query) stands in for them.
"""

from __future__ import annotations

from typing import Any

from waa.perception.grounding.sim_names import PRIVILEGED_KEY


def sim(data: dict[str, Any] | None) -> dict[str, Any]:
    """The simulator-only part of a feedback's data (empty when there is none)."""
    return (data or {}).get(PRIVILEGED_KEY) or {}


def label(data: dict[str, Any] | None, default: str = "") -> str:
    """What a detection found, by its scene name (``akita_black_bowl_2``, ``wooden_cabinet_1/top_drawer``)."""
    return str(sim(data).get("label") or (data or {}).get("label") or default)


def instances(data: dict[str, Any] | None) -> list[dict[str, Any]]:
    """Every instance a detection matched (``label``, ``centroid`` or ``None``), the found one first."""
    return list(sim(data).get("instances") or [])


def alternatives(data: dict[str, Any] | None) -> list[str]:
    """The scene names of what a detection matched as well, the found one first."""
    return list(sim(data).get("alternatives") or [])
