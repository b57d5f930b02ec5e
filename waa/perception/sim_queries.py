"""Query handling shared by the ``sim`` backend: validation, exact labels, feedback text."""

from __future__ import annotations

import re

import numpy as np
from numpy.typing import NDArray

from waa.perception.grounding import GroundingError
from waa.perception.grounding_types import Region
from waa.perception.query_words import ParsedQuery, parse_query
from waa.perception.sim_entities import Entity


def check_query(query: object) -> ParsedQuery:
    if not isinstance(query, str) or not query.strip():
        raise GroundingError(f"query must be a non-empty string naming something in the scene, got {query!r}")
    parsed = parse_query(query)
    if not parsed.words:
        raise GroundingError(
            f"query {query!r} has no words that name a thing; say what it is (e.g. 'black bowl', 'top drawer')"
        )
    return parsed


def explicit_labels(text: str, entities: list[Entity]) -> list[Entity]:
    """Entities named by their exact label in the query (the longest label wins). Labels
    that are plain words (``cube``, ``table``) go through word matching instead, so that
    "green cube" is not taken as a label."""
    low = text.lower()
    hits = [
        e
        for e in entities
        if re.search(r"[_/0-9A-Z]", e.label)
        and re.search(r"(?<![a-z0-9_/])" + re.escape(e.label.lower()) + r"(?![a-z0-9_])", low)
    ]
    if not hits:
        return []
    longest = max(len(e.label) for e in hits)
    return [e for e in hits if len(e.label) == longest]


def no_match_message(parsed: ParsedQuery, entities: list[Entity]) -> str:
    things = [e.label for e in entities if e.kind != "site"]
    sites = [e.label for e in entities if e.kind == "site"]
    msg = (
        f"no match for {parsed.text!r} (words: {', '.join(sorted(parsed.words))}); candidates are: {', '.join(things)}"
    )
    if sites:
        msg += f"; goal regions (say 'region', 'front', 'inside' …): {', '.join(sites)}"
    return msg


def inside_text(within: Region | None) -> str:
    return "" if within is None else f" inside region {within.label!r}"


def fmt(v: NDArray[np.float64]) -> str:
    return ", ".join(f"{c:.3f}" for c in v)


def describe_region(r: Region) -> str:
    size = (r.box[1] - r.box[0]) * 100
    text = (
        f"{r.label} ({r.kind}): {len(r.points)} visible points, centroid [{fmt(r.centroid)}] m, "
        f"extent {size[0]:.1f} x {size[1]:.1f} x {size[2]:.1f} cm"
    )
    others = [a for a in r.alternatives if a.label != r.label]
    if others:
        text += "; also matching: " + "; ".join(a.describe() for a in others)
    return text
