"""An Editor's proposed edit of the library, checked for shape before it is staged."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

from waa.skills.format import OPTIONAL_SECTIONS, POLARITIES, REQUIRED_SECTIONS
from waa.skills.parse import ID_PATTERN

OPERATIONS = ("add", "revise", "retire", "defer")
CHANGES = ("add", "revise", "retire")


@dataclass
class StateProposal:
    """A key-state card to write: what holds, checks, and references as demonstration frames."""

    id: str
    holds: str
    checks: list[str]
    references: list[dict[str, Any]] = field(default_factory=list)  # {"frame", "polarity", "caption"}


@dataclass
class EditProposal:
    """One proposed change (see the Editor prompt for the fields)."""

    operation: str
    skill: str
    rationale: str
    evidence_frames: list[int]
    description: str = ""
    when_to_use: str = ""
    sections: dict[str, str] = field(default_factory=dict)
    states: list[StateProposal] = field(default_factory=list)
    applicability_change: str = ""

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _state(raw: Any, i: int, frames: set[int], problems: list[str], panels: list[str] | None) -> StateProposal | None:
    where = f"states[{i}]"
    if not isinstance(raw, dict):
        problems.append(f"{where} must be an object with id, holds, checks, references")
        return None
    sid, holds, checks = raw.get("id"), raw.get("holds"), raw.get("checks")
    n0 = len(problems)
    if not isinstance(sid, str) or not ID_PATTERN.match(sid):
        problems.append(f"{where}: 'id' must be lower-case letters, digits, '_' or '-' (got {sid!r})")
    if not isinstance(holds, str) or not holds.strip():
        problems.append(f"{where}: 'holds' must be a non-empty string")
    if not isinstance(checks, list) or not checks or not all(isinstance(c, str) and c.strip() for c in checks):
        problems.append(f"{where}: 'checks' must be a non-empty list of strings")
    refs = raw.get("references") or []
    if not isinstance(refs, list):
        problems.append(f"{where}: 'references' must be a list")
        refs = []
    for j, r in enumerate(refs):
        if not isinstance(r, dict) or r.get("frame") not in frames:
            problems.append(f"{where}.references[{j}]: 'frame' must be one of the source frames {sorted(frames)}")
        elif r.get("polarity", "positive") not in POLARITIES:
            problems.append(f"{where}.references[{j}]: 'polarity' must be one of {', '.join(POLARITIES)}")
        elif panels is not None and r.get("panel") is not None and r["panel"] not in panels:
            problems.append(f"{where}.references[{j}]: no panel {r['panel']!r}; panels are: {', '.join(panels)}")
    if len(problems) > n0:
        return None
    return StateProposal(sid, " ".join(holds.split()), [" ".join(c.split()) for c in checks], list(refs))


def check_proposal(
    obj: dict[str, Any], existing: set[str], frames: set[int], panels: list[str] | None = None
) -> tuple[EditProposal | None, list[str]]:
    """Shape rules of a proposal; the skill text itself is validated after staging.

    Args:
        obj: The Editor's JSON object.
        existing: Names of the library's skills.
        frames: Frames of the demonstration that may be cited.
        panels: Canvas panel names a reference may crop (``None``: the frames have no panels).
    """
    problems: list[str] = []
    op, skill = obj.get("operation"), obj.get("skill")
    if op not in OPERATIONS:
        return None, [f"'operation' must be one of {', '.join(OPERATIONS)} (got {op!r})"]
    rationale = obj.get("rationale")
    if not isinstance(rationale, str) or not rationale.strip():
        problems.append("'rationale' must say why, in one or two sentences")
    ev = obj.get("evidence_frames") or []
    if not isinstance(ev, list) or not all(isinstance(f, int) and not isinstance(f, bool) for f in ev):
        problems.append("'evidence_frames' must be a list of frame numbers")
        ev = []
    if op == "defer":
        return (None, problems) if problems else (EditProposal(op, str(skill or ""), rationale, ev), [])
    if not ev:
        problems.append("an edit needs 'evidence_frames': the source frames that support it")
    if sorted(set(ev) - frames):
        problems.append(f"evidence frames {sorted(set(ev) - frames)} are not source frames ({sorted(frames)})")
    if not isinstance(skill, str) or not ID_PATTERN.match(skill):
        problems.append(f"'skill' must be a lower-case id (got {skill!r})")
    elif op == "add" and skill in existing:
        problems.append(f"skill {skill!r} already exists: use 'revise', or choose a new name")
    elif op in ("revise", "retire") and skill not in existing:
        problems.append(f"there is no skill {skill!r} to {op}; skills are: {', '.join(sorted(existing))}")
    if op == "retire":
        return (None, problems) if problems else (EditProposal(op, skill, rationale, ev), [])
    sections = obj.get("sections")
    known = REQUIRED_SECTIONS + OPTIONAL_SECTIONS
    if not isinstance(sections, dict) or not all(isinstance(v, str) for v in sections.values()):
        problems.append(f"'sections' must map section titles ({', '.join(known)}) to text")
        sections = {}
    missing = [s for s in REQUIRED_SECTIONS if not str(sections.get(s, "")).strip()]
    if missing:
        problems.append(f"'sections' lacks {', '.join(missing)}")
    unknown = [s for s in sections if s not in known]
    if unknown:
        problems.append(f"unknown sections {unknown}; the sections are: {', '.join(known)}")
    for key in ("description", "when_to_use"):
        if not isinstance(obj.get(key), str) or not obj[key].strip():
            problems.append(f"'{key}' must be a non-empty string")
    raw_states = obj.get("states") or []
    if not isinstance(raw_states, list):
        problems.append("'states' must be a list")
        raw_states = []
    states = [s for i, r in enumerate(raw_states) if (s := _state(r, i, frames, problems, panels)) is not None]
    if problems:
        return None, problems
    return EditProposal(
        op,
        skill,
        rationale.strip(),
        sorted(set(ev)),
        " ".join(obj["description"].split()),
        " ".join(obj["when_to_use"].split()),
        {k: v.strip() for k, v in sections.items()},
        states,
        str(obj.get("applicability_change") or "").strip(),
    ), []
