"""Query handling shared by the ``sim`` backend: validation, exact labels, feedback text.

Feedback text names things in words (:mod:`waa.perception.grounding.sim_names`), never by their labels.
"""

from __future__ import annotations

import re

import numpy as np
from numpy.typing import NDArray

from waa.perception.grounding.base import GroundingError
from waa.perception.grounding.query_words import ParsedQuery, parse_query
from waa.perception.grounding.sim_entities import Entity
from waa.perception.grounding.sim_names import plural
from waa.perception.grounding.types import Region, describe_others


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


def _counted(phrases: list[str]) -> list[str]:
    """Each phrase once, in order; one said n times becomes ``n <plural>`` (``2 akita black bowls``)."""
    counts: dict[str, int] = {}
    for ph in phrases:
        counts[ph] = counts.get(ph, 0) + 1
    return [ph if n == 1 else f"{n} {plural(ph.removeprefix('the '))}" for ph, n in counts.items()]


def no_match_message(parsed: ParsedQuery, things: list[str], sites: list[str]) -> str:
    """A failed query's message: what was asked, the words it was reduced to, and what the scene holds
    (``things``: its objects, fixtures and parts, ``sites``: its goal regions, both in words)."""
    msg = (
        f"no match for {parsed.text!r} (words: {', '.join(sorted(parsed.words))}); "
        f"candidates are: {', '.join(_counted(things))}"
    )
    if sites:
        msg += f"; goal regions (say 'region', 'front', 'inside' …): {', '.join(_counted(sites))}"
    return msg


def inside_text(within: Region | None) -> str:
    return "" if within is None else f" inside {within.words}"


def fmt(v: NDArray[np.float64]) -> str:
    return ", ".join(f"{c:.3f}" for c in v)


def describe_region(r: Region) -> str:
    size = (r.box[1] - r.box[0]) * 100
    text = (
        f"{r.words} ({r.kind}): {len(r.points)} visible points, centroid [{fmt(r.centroid)}] m, "
        f"extent {size[0]:.1f} x {size[1]:.1f} x {size[2]:.1f} cm"
    )
    others = describe_others(r.alternatives)
    if others:
        text += "; also matching: " + others
    return text
