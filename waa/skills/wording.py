"""Wording rules of skill text: numbers only as tentative ranges, no coordinates.

A skill describes relations to establish in the current scene; a bare ``4 cm`` or a
coordinate triple reads as a parameter to copy. Ranges (``3-5 cm``) and bounds
(``at most 3 cm``, ``about 10 degrees``) are fine.
"""

from __future__ import annotations

import re

_UNIT = r"(?:mm|cm|m|deg|degrees?|°|rad)"
_NUM = r"\d+(?:\.\d+)?"
_RANGE = re.compile(rf"{_NUM}\s*{_UNIT}?\s*(?:-|–|to|and)\s*{_NUM}\s*{_UNIT}(?![\w])", re.IGNORECASE)
_SINGLE = re.compile(rf"(?<![\w.\-–]){_NUM}\s*{_UNIT}(?![\w])", re.IGNORECASE)
_QUALIFIERS = (
    "up to",
    "at most",
    "at least",
    "about",
    "around",
    "roughly",
    "approximately",
    "~",
    "under",
    "below",
    "less than",
    "more than",
    "within",
    "beyond",
    "over",
    "no more than",
    "a few",
    "±",
    "+/-",
)
_TRIPLE = re.compile(rf"[\[(]\s*-?{_NUM}\s*,\s*-?{_NUM}\s*,\s*-?{_NUM}\s*(?:,\s*-?{_NUM}\s*)?[\])]")


def wording_problems(text: str) -> list[tuple[int, str]]:
    """``(0-based line index within text, message)`` for every rule broken."""
    out = []
    for i, line in enumerate(text.split("\n")):
        masked = _RANGE.sub(lambda m: " " * len(m.group(0)), line)
        for m in _SINGLE.finditer(masked):
            before = masked[: m.start()].lower().rstrip()
            if any(before.endswith(q) for q in _QUALIFIERS):
                continue
            out.append(
                (
                    i,
                    f"'{m.group(0)}' is a fixed number; write a tentative range (e.g. '2-4 cm') "
                    "or a bound ('at most 3 cm') to be adjusted from feedback",
                )
            )
        for m in _TRIPLE.finditer(line):
            msg = f"'{m.group(0)}' looks like coordinates; describe the relation instead (objects move between scenes)"
            out.append((i, msg))
    return out
