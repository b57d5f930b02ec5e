"""Reading an object's name off the scene when the instruction calls it something else.

A failed ``detect_region`` of a privileged backend lists the scene's candidates in its data
(``chefmate_8_frypan_1``, ``flat_stove_1``, ...; its message says them in words).
:func:`match_candidate` picks the one whose name parts spell the query's words ("frying" ~
"fry…", "pan" in "frypan"), as a person reading that list would; the pilot then asks for it by
that name.
"""

from __future__ import annotations

import re
from typing import Any

from waa.agents.scripted.sim_data import sim


def candidates_in(data: dict[str, Any] | None) -> list[str]:
    """The scene names (objects, fixtures, parts: not goal regions) a failed detection's data lists
    as its candidates (empty when it lists none)."""
    return [str(c) for c in sim(data).get("candidates") or []]


def _word_matches(word: str, token: str) -> bool:
    if len(word) < 3 or len(token) < 3:
        return word == token
    return word in token or token in word or (word[:3] == token[:3] and word[-2:] == token[-2:])


def _spelled(word: str, tokens: list[str]) -> bool:
    """``word`` is one of ``tokens``, contained in one, or shares its start with one (frying ~ frypan)."""
    return any(_word_matches(word, t) or (len(word) >= 4 and t.startswith(word[:3])) for t in tokens)


def match_candidate(query: str, candidates: list[str]) -> str | None:
    """The candidate that spells the most of ``query``'s words (at least half of them), when one
    alone does; ``None`` otherwise. Parts (``fixture/part``) only match a query naming the part."""
    words = [w for w in re.split(r"[^a-z0-9]+", query.lower()) if w and not w.isdigit()]
    if not words:
        return None
    scored = []
    for c in candidates:
        tokens = [t for t in re.split(r"[^a-z0-9]+", c.lower()) if t and not t.isdigit()]
        score = sum(_spelled(w, tokens) for w in words)
        part = c.split("/", 1)[1] if "/" in c else ""
        if part and not any(_spelled(w, re.split(r"[^a-z0-9]+", part.lower())) for w in words):
            continue
        scored.append((score, c))
    scored.sort(key=lambda sc: -sc[0])
    if not scored or 2 * scored[0][0] < len(words) or scored[0][0] == 0:
        return None
    if len(scored) > 1 and scored[1][0] == scored[0][0]:
        return None
    return scored[0][1]


#: Colour words, as the scene's names use them ("white_yellow_mug_1" is the yellow and white mug).
COLOURS = frozenset("red green blue yellow black white orange purple pink brown grey gray silver gold".split())


def _colours(text: str) -> set[str]:
    return {w for w in re.split(r"[^a-z]+", text.lower()) if w in COLOURS}


def extra_colours(query: str, label: str) -> set[str]:
    """Colours ``label``'s name has that ``query`` does not mention ("white mug" vs white_yellow_mug_1)."""
    return _colours(label) - _colours(query)


def closest_colours(query: str, labels: list[str]) -> str | None:
    """Of look-alikes, the one whose name's colours are exactly the query's, else one that names
    no colour (a plain "porcelain" mug is the "white mug" when the other is yellow and white);
    ``None`` when neither exists."""
    asked = _colours(query)
    exact = [lb for lb in labels if _colours(lb) == asked]
    plain = [lb for lb in labels if not _colours(lb)]
    for group in (exact, plain):
        if group:
            return group[0]
    return None
