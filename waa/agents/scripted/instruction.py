"""Reading a task instruction into steps the scripted pilot can carry out.

The scripted pilot knows the goal only from the instruction text (never from the
benchmark's goal predicates). An instruction becomes a list of :class:`Step`: an
action, the object phrase it acts on (with its disambiguating spatial words, e.g.
"between the plate and the ramekin") and, for placing, the relation and target.
Object phrases stay free text; grounding them is the pilot's job at run time.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Literal

Action = Literal["pick_place", "open", "close", "turn_on", "turn_off", "push", "lift", "restack"]
Relation = Literal["on", "in", "front_of", "behind", "left_of", "right_of", "under"]


class InstructionParseError(ValueError):
    """The instruction matches no task family the scripted pilot knows."""


@dataclass(frozen=True)
class Selector:
    """Spatial words that pick one object among look-alikes.

    ``relation`` is one of ``between``, ``not_between``, ``next_to``, ``on``, ``in``,
    ``center``, ``left``, ``right``, ``front``, ``back``, ``middle``; ``anchors`` are
    the object phrases it refers to (and, for ``in``, the drawer level in ``part``).
    """

    relation: str
    anchors: tuple[str, ...] = ()
    part: str = ""


@dataclass(frozen=True)
class ObjectPhrase:
    noun: str
    selector: Selector | None = None


@dataclass(frozen=True)
class Step:
    """One thing to achieve. ``part`` names a drawer level (top/middle/bottom) for
    open/close and for placing into a drawer."""

    action: Action
    obj: ObjectPhrase | None = None
    relation: Relation | None = None
    target: ObjectPhrase | None = None
    part: str = ""


_ART = r"(?:the\s+|a\s+)?"
_LEVEL = r"(top|middle|bottom)"


def _clean(s: str) -> str:
    s = re.sub(r"\s+", " ", s.strip().lower().rstrip("."))
    return re.sub(r"^(the|a)\s+", "", s)


def parse_selector(text: str) -> Selector | None:
    """Spatial words after an object noun ("next to the plate", "on the stove" …)."""
    t = _clean(text)
    if not t:
        return None
    if m := re.fullmatch(rf"(not )?between {_ART}(.+?) and {_ART}(.+)", t):
        return Selector("not_between" if m[1] else "between", (_clean(m[2]), _clean(m[3])))
    if m := re.fullmatch(rf"next to {_ART}(.+)", t):
        return Selector("next_to", (_clean(m[1]),))
    if m := re.fullmatch(rf"in {_ART}{_LEVEL} (?:layer|drawer) of {_ART}(.+)", t):
        return Selector("in", (_clean(m[2]),), part=m[1])
    if m := re.fullmatch(rf"on (?:{_ART}top of )?{_ART}(.+)", t):
        rel = "left" if m[1] == "left" else "right" if m[1] == "right" else "on"
        return Selector(rel) if rel != "on" else Selector("on", (_clean(m[1]),))
    if re.fullmatch(r"(?:from|at|in) (?:the )?(?:table )?cent(?:er|re)(?: of the table)?", t):
        return Selector("center")
    if m := re.fullmatch(r"(?:at|in) the (front|back|middle)", t):
        return Selector(m[1])
    raise InstructionParseError(f"unknown spatial phrase {text!r}")


_SELECTOR_START = r"(?:not between|between|next to|on|in|from|at)\b"


def parse_object(text: str) -> ObjectPhrase:
    """``"akita black bowl between the plate and the ramekin"`` -> noun + selector."""
    t = _clean(text)
    m = re.match(rf"(.+?)\s+({_SELECTOR_START}.*)$", t)
    if m:
        return ObjectPhrase(_clean(m[1]), parse_selector(m[2]))
    return ObjectPhrase(t)


_TARGET = re.compile(
    r"^(?P<rel>on top of|on the top of|on|in|into|inside|to the (?:front|back|left|right) of|under)"
    r"(?=\s|$)\s*(?P<rest>.*)$"
)
_REL = {
    "on top of": "on",
    "on the top of": "on",
    "on": "on",
    "in": "in",
    "into": "in",
    "inside": "in",
    "to the front of": "front_of",
    "to the back of": "behind",
    "to the left of": "left_of",
    "to the right of": "right_of",
    "under": "under",
}


def _place(obj: str, target: str, action: Action = "pick_place") -> Step:
    # "to the <side> ..." names a region beside X, even when a noun follows the side word
    # ("to the right compartment of the caddy" is the table right of it); "in the ..." names a compartment
    target = re.sub(r"^to the (front|back|left|right) (?!of\b)[a-z ]+? of ", r"to the \1 of ", _clean(target))
    m = _TARGET.match(target)
    if not m:
        raise InstructionParseError(f"cannot read the placement {target!r}")
    rest = _clean(m["rest"])
    part = "top" if m["rel"] in ("on top of", "on the top of") else ""
    if lm := re.fullmatch(rf"{_LEVEL} (?:layer|drawer) of {_ART}(.+)", rest):
        part, rest = lm[1], _clean(lm[2])
    elif lm := re.fullmatch(rf"(front|back|left|right) compartment of {_ART}(.+)", rest):
        part, rest = lm[1], _clean(lm[2])
    if rest in ("it", "them", ""):
        rest = ""  # "put the bowl inside": the container named by an earlier step
    relation = _REL[m["rel"]]
    try:
        target = parse_object(rest) if rest else None  # "on the black bowl in the middle": a look-alike
    except InstructionParseError:
        target = ObjectPhrase(rest)
    return Step(action, parse_object(obj), relation, target, part)  # type: ignore[arg-type]


def _clause(c: str) -> list[Step]:
    c = _clean(c)
    if m := re.fullmatch(rf"(open|close) {_ART}{_LEVEL} (?:layer|drawer) of {_ART}(.+)", c):
        return [Step(m[1], ObjectPhrase(_clean(m[3])), part=m[2])]  # type: ignore[arg-type]
    if m := re.fullmatch(rf"(open|close) {_ART}(.+)", c):
        return [Step(m[1], ObjectPhrase(_clean(m[2])))]  # type: ignore[arg-type]
    if m := re.fullmatch(rf"turn (on|off) {_ART}(.+)", c):
        return [Step("turn_on" if m[1] == "on" else "turn_off", ObjectPhrase(_clean(m[2])))]
    if m := re.fullmatch(rf"lift {_ART}(.+)", c):
        return [Step("lift", ObjectPhrase(_clean(m[1])))]
    if m := re.fullmatch(rf"push {_ART}(.+?) (to the front of .+)", c):
        return [_place(m[1], m[2], "push")]
    if m := re.fullmatch(rf"restack them so {_ART}(.+?) is on top of {_ART}(.+)", c):
        return [Step("restack", ObjectPhrase(_clean(m[1])), "on", ObjectPhrase(_clean(m[2])))]
    if m := re.fullmatch(rf"(?:put|place|stack) {_ART}(.+?) ((?:on|in|into|inside|to|under)\b.*)", c):
        return [_placement_split(m[1], m[2])]
    raise InstructionParseError(f"no task family matches {c!r}")


def _placement_split(obj: str, tail: str) -> Step:
    """Split "bowl at the back on the plate" / "bowl in the top drawer ..." at the last
    placement preposition that leaves a valid object phrase."""
    words = f"{obj} {tail}".split()
    for i in range(len(words) - 1, 0, -1):
        if words[i] in ("on", "in", "into", "inside", "to", "under"):
            try:
                return _place(" ".join(words[:i]), " ".join(words[i:]))
            except InstructionParseError:
                continue
    raise InstructionParseError(f"cannot read the placement in {obj} {tail!r}")


def parse_instruction(text: str) -> list[Step]:
    """Steps of an instruction, in order.

    Raises:
        InstructionParseError: with the part that no known task family matches.
    """
    t = _clean(text)
    if ":" in t:  # "the green cube is on the red cube: restack them so …" — the goal follows
        t = _clean(t.split(":", 1)[1])
    if m := re.fullmatch(rf"pick(?: up)? {_ART}(.+?) and (?:place|put) (?:it|them) (.+)", t):
        return [_place(m[1], m[2])]
    parts = re.split(r" and (?=(?:put|place|open|close|turn|push|pick|stack|lift)\b)", t)
    steps: list[Step] = []
    for p in parts:
        steps.extend(_clause(p))
    return _stack_at_destination(steps)


def _stack_at_destination(steps: list[Step]) -> list[Step]:
    """ "stack A on B and place them in C" as "put B in C, then A on B": the same end state, and
    no carry of a stack (a bowl with another inside has no rim left for the fingers)."""
    out: list[Step] = []
    i = 0
    while i < len(steps):
        s, n = steps[i], steps[i + 1] if i + 1 < len(steps) else None
        stack = s.action == "pick_place" and s.relation == "on" and s.target is not None
        if stack and n is not None and n.action == "pick_place" and n.obj is not None and n.obj.noun == "them":
            out += [Step("pick_place", s.target, n.relation, n.target, n.part), s]
            i += 2
        else:
            out.append(s)
            i += 1
    return out
