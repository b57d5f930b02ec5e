"""Words of a grounding query: normalisation, synonyms, phrase rewrites and match scores.

A query such as ``"the akita black bowl between the plate and the ramekin"`` is reduced to
its *head* content words (``akita black bowl``): spatial qualifiers ("between", "next to",
"on" …) are cut off and reported, because choosing among look-alike instances is the
pilot's job. A few LIBERO phrasings are rewritten first so they keep their meaning:
"the top of the cabinet / drawer" is the cabinet's top surface, "the top layer of the
drawer" is the top drawer, "the front of the stove" is the table region in front of it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

#: Query word -> the canonical word entity names use.
SYNONYMS: dict[str, str] = {
    "knob": "button",
    "switch": "button",
    "dial": "button",
    "layer": "drawer",
    "level": "drawer",
    "shelf": "drawer",
    "cooky": "cookie",
    "biscuit": "cookie",
    "stovetop": "stove",
    "cooktop": "stove",
    "hob": "stove",
    "dish": "plate",
    "bin": "basket",
    "block": "cube",
    "barbecue": "bbq",
    "centre": "center",
    "grip": "handle",
    "pull": "handle",
    "jar": "can",
    "tin": "can",
    "carton": "carton",
    "cupboard": "cabinet",
    "dresser": "cabinet",
    "racks": "rack",
    "interior": "inside",
}

#: Words that carry no identity.
STOPWORDS = frozenset(
    "the a an of this that these those it its some any one please object thing item "
    "pick place put grasp grab take get find locate detect move lift push open close turn".split()
)

#: Words that start a spatial qualifier: the head phrase ends before them.
CUTTERS = frozenset(
    "between next near nearest beside besides by on onto upon in into inside within from under "
    "underneath below beneath above over behind at not closest close farthest far away with to "
    "toward towards and or".split()
)

#: Spatial words that name a place when a query is only a place ("inside the basket").
PLACE_WORDS = {
    "in": "inside",
    "into": "inside",
    "within": "inside",
    "inside": "inside",
    "between": "between",
    "next": "next",
}

_REWRITES: list[tuple[re.Pattern[str], str]] = [
    (
        re.compile(
            r"\b(?:the\s+)?top\s+(?:side\s+|surface\s+)?of\s+(?:the\s+)?(?:wooden\s+)?(?:cabinet|drawers?|dresser)\b"
        ),
        " cabinet top surface ",
    ),
    (re.compile(r"\b(?:the\s+)?surface\s+of\s+(?:the\s+)?(?:wooden\s+)?cabinet\b"), " cabinet top surface "),
    (
        re.compile(
            r"\b(top|middle|bottom)\s+(?:layer|level|shelf|drawer)\s+of\s+(?:the\s+)?(?:wooden\s+)?"
            r"(?:cabinet|drawers?)\b"
        ),
        r" \1 drawer ",
    ),
    (re.compile(r"\b(?:in\s+)?(?:the\s+)?front\s+of\s+(?:the\s+)?(?:flat\s+)?stove\b"), " stove front "),
    (re.compile(r"\b(?:on\s+)?(?:the\s+)?top\s+of\b"), " on top "),
]

_CAMEL = re.compile(r"(?<=[a-z])(?=[A-Z])")


def normalise(word: str) -> str:
    """Lower-case singular canonical form of one word (``cookies`` -> ``cookie``)."""
    w = word.lower()
    if len(w) > 4 and w.endswith("ies"):
        w = w[:-3] + "y"
    elif len(w) > 4 and w.endswith(("xes", "ches", "shes")):
        w = w[:-2]
    elif len(w) > 3 and w.endswith("s") and not w.endswith(("ss", "us")):
        w = w[:-1]
    return SYNONYMS.get(w, w)


def split_words(text: str) -> list[str]:
    """Raw lower-case words of a name or query (``cubeA`` -> ``cube a``; digits dropped)."""
    text = _CAMEL.sub(" ", text)
    return [w for w in re.split(r"[^a-z]+", text.lower()) if w]


def name_words(label: str) -> set[str]:
    """Canonical words of an entity name such as ``glazed_rim_porcelain_ramekin_1``."""
    return {normalise(w) for w in split_words(label) if w not in ("main", "g")}


@dataclass(frozen=True)
class ParsedQuery:
    """A query reduced to what identifies the thing.

    Attributes:
        text: The query as given.
        words: Canonical content words of the head phrase.
        qualifier: The cut-off spatial qualifier (empty when there was none).
    """

    text: str
    words: frozenset[str]
    qualifier: str


def parse_query(query: str) -> ParsedQuery:
    """Rewrite, cut at the first spatial word and keep the canonical content words.

    When the query *starts* with a spatial word (``"inside the basket"``,
    ``"between the plate and the ramekin"``) nothing is cut: the whole phrase names a place.
    """
    text = " " + _CAMEL.sub(" ", query).lower() + " "
    for pattern, repl in _REWRITES:
        text = pattern.sub(repl, text)
    raw = [w for w in re.split(r"[^a-z]+", text) if w]
    content = [w for w in raw if w not in STOPWORDS]
    if content and content[0] in CUTTERS:  # a place phrase: keep it whole, with its place words
        words = {PLACE_WORDS.get(w, normalise(w)) for w in content}
        words = frozenset(w for w in words if w not in CUTTERS or w in PLACE_WORDS.values())
        return ParsedQuery(query, words, "")
    head, qualifier = raw, ""
    for i, w in enumerate(raw):
        if w in CUTTERS:
            head, qualifier = raw[:i], " ".join(raw[i:])
            break
    words = frozenset(normalise(w) for w in head if w not in STOPWORDS)
    return ParsedQuery(query, words, qualifier)


#: Colour words: a query's colour must not contradict the entity's ("green cube" is not the red one).
COLOURS = frozenset("red green blue yellow black white orange purple pink brown grey gray silver gold".split())


def match_score(query: frozenset[str], words: frozenset[str], keys: frozenset[str]) -> float:
    """How well an entity's ``words`` cover the query (0 when it does not match).

    ``matched / len(query)`` minus 0.01 per entity word the query does not mention (so the
    plainest name wins a tie: "cabinet" picks the cabinet, not its top drawer). An entity
    with ``keys`` matches only when the query mentions one of them (a goal region needs
    "front", "inside" …); one whose colour contradicts the query's does not match.
    """
    if not query:
        return 0.0
    matched = len(query & words)
    if matched == 0 or (keys and not query & keys):
        return 0.0
    asked, has = query & COLOURS, words & COLOURS
    if asked and has and not asked & has:
        return 0.0
    return matched / len(query) - 0.01 * len(words - query)
