"""Reading and checking skill folders: every problem with its file and line, never a partial skill.

Every file is read through the skill folder's :class:`~waa.traces.recorded.RecordedFolder`; what
it refuses (a path that leaves the skill, a file over its limit, a corrupt image, a calibration
that is no calibration) raises :class:`~waa.traces.errors.RecordedDataError` and nothing is loaded.
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

from waa.skills import format as F
from waa.skills.calibration import calibration_missing
from waa.skills.errors import SkillValidationError
from waa.skills.frontmatter import MarkedFile, read_marked
from waa.skills.problems import Problem
from waa.skills.recorded import check_tree, open_folder
from waa.skills.wording import wording_problems
from waa.traces.errors import RecordedDataError
from waa.traces.recorded import RecordedFolder, check_relative

#: An id: also a folder name, so no '/', '.', or trailing newline (``\Z``, not ``$``).
ID_PATTERN = re.compile(r"^[a-z0-9][a-z0-9_\-]*\Z")
SKILL_FIELDS = ("name", "description", "when_to_use", "version", "provenance")
STATE_FIELDS = ("id", "holds", "checks", "references")
REFERENCE_FIELDS = ("id", "image", "polarity", "panel", "calibration", "caption", "source")
_HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*$")


class _Checker:
    """Collects problems for one marked file."""

    def __init__(self, mf: MarkedFile, problems: list[Problem]) -> None:
        self.mf = mf
        self.problems = problems

    def add(self, line: int, message: str) -> None:
        self.problems.append(Problem(self.mf.path, line, message))

    def unknown_keys(self, data: dict[str, Any], allowed: tuple[str, ...], *prefix: str | int) -> None:
        for k in data:
            if k not in allowed:
                self.add(self.mf.line(*prefix, k), f"unknown field {k!r}; the fields are: {', '.join(allowed)}")

    def text(self, data: dict[str, Any], key: str, limit: int, *prefix: str | int, required: bool = True) -> str:
        line = self.mf.line(*prefix, key)
        if key not in data or data[key] is None:
            if required:
                where = ".".join(str(p) for p in (*prefix, key))
                self.add(line if prefix else self.mf.line(), f"missing field {where!r}")
            return ""
        v = data[key]
        if not isinstance(v, str) or not v.strip():
            self.add(line, f"{key!r} must be a non-empty text")
            return ""
        v = " ".join(v.split())
        if len(v) > limit:
            self.add(line, f"{key!r} is {len(v)} characters; at most {limit} (shorten it)")
        return v

    def ident(self, data: dict[str, Any], key: str, *prefix: str | int) -> str:
        v = data.get(key)
        line = self.mf.line(*prefix, key)
        if v is None:
            self.add(line if prefix else self.mf.line(), f"missing field {key!r}")
            return ""
        if not isinstance(v, str) or not ID_PATTERN.match(v):
            self.add(line, f"{key!r} must be lower-case letters, digits, '_' or '-' (got {v!r})")
            return ""
        return v


def _named(c: _Checker, skill: RecordedFolder, state_rel: str, rel: str, line: int, what: str) -> str:
    """The path a card names (``rel``, relative to its state folder ``state_rel``), checked: relative, no ``..``,
    inside the skill after resolving links; returned relative to the skill.

    Raises:
        RecordedDataError: ``CARD:LINE: reason`` for an absolute path, a ``..`` or a link out of the skill.
    """
    try:
        joined = f"{state_rel}/{check_relative(rel, what).as_posix()}"
        skill.path(joined, what, must_exist=False)
    except RecordedDataError as e:
        raise RecordedDataError(f"{c.mf.path}:{line}: {e}") from None
    return joined


def _reference(c: _Checker, skill: RecordedFolder, state_rel: str, i: int, raw: Any) -> F.Reference | None:
    if not isinstance(raw, dict):
        c.add(c.mf.line("references", i), "each reference must be a mapping (id, image, polarity, panel, ...)")
        return None
    p = ("references", i)
    n0 = len(c.problems)
    c.unknown_keys(raw, REFERENCE_FIELDS, *p)
    rid = c.ident(raw, "id", *p)
    files: dict[str, Path] = {}
    for key, what in (("image", "reference image"), ("calibration", "calibration")):
        value, line = raw.get(key), c.mf.line(*p, key)
        if not isinstance(value, str) or not value.strip():
            c.add(line, f"{key!r} must be a path relative to {c.mf.path.parent.name}/ (got {value!r})")
            continue
        rel = _named(c, skill, state_rel, value, line, what)
        if not skill.path(rel, what, must_exist=False).exists():
            c.add(line, f"missing {key} {value}")
            continue
        if key == "image":
            with skill.open_image(rel, what):
                pass  # decoded within the limits, or refused
        else:
            missing = calibration_missing(skill.read_json(rel, what), skill.name(rel))
            if missing:
                c.add(line, f"calibration {value} lacks {', '.join(missing)}")
        files[key] = Path(skill.name(rel))
    polarity = raw.get("polarity")
    if polarity not in F.POLARITIES:
        c.add(c.mf.line(*p, "polarity"), f"'polarity' must be one of {', '.join(F.POLARITIES)} (got {polarity!r})")
    panel = c.text(raw, "panel", 40, *p)
    caption = c.text(raw, "caption", F.MAX_CAPTION_CHARS, *p, required=False)
    source = raw.get("source") or {}
    if not isinstance(source, dict):
        c.add(c.mf.line(*p, "source"), "'source' must be a mapping (run, turn)")
        source = {}
    if len(c.problems) > n0:
        return None
    return F.Reference(rid, files["image"], str(polarity), panel, files["calibration"], caption, dict(source))


def _open(
    skill: RecordedFolder, rel: str, kind: str, problems: list[Problem]
) -> tuple[MarkedFile, _Checker, dict, int] | None:
    """The front-matter file ``rel`` of a ``kind`` folder with its checker; ``None`` (problems added) if unusable."""
    if not skill.path(rel, kind, must_exist=False).is_file():
        where = Path(skill.name(rel)).parent
        problems.append(Problem(where, 0, f"a {kind} folder needs a {Path(rel).name}"))
        return None
    mf = read_marked(skill, rel)
    problems += mf.problems
    if mf.problems:
        return None
    return mf, _Checker(mf, problems), mf.data, len(problems)


def parse_state(skill: RecordedFolder, name: str, problems: list[Problem]) -> F.StateCard | None:
    """The state card ``states/<name>`` of ``skill``; ``None`` (with problems added) when it is broken.

    Raises:
        RecordedDataError: When the card or a file it names is refused (see :mod:`waa.skills.recorded`).
    """
    state_rel = f"{F.STATES_DIR}/{name}"
    opened = _open(skill, f"{state_rel}/{F.STATE_FILE}", "state", problems)
    if opened is None:
        return None
    mf, c, d, n0 = opened
    c.unknown_keys(d, STATE_FIELDS)
    sid = c.ident(d, "id")
    if sid and sid != name:
        c.add(mf.line("id"), f"id {sid!r} must equal the folder name {name!r}")
    holds = c.text(d, "holds", F.MAX_HOLDS_CHARS)
    checks_raw = d.get("checks")
    checks: list[str] = []
    if not isinstance(checks_raw, list) or not checks_raw:
        c.add(mf.line("checks"), "'checks' must be a list of 1-4 observable outcome checks")
    else:
        if len(checks_raw) > F.MAX_CHECKS:
            c.add(mf.line("checks"), f"{len(checks_raw)} checks; at most {F.MAX_CHECKS}")
        for i, chk in enumerate(checks_raw):
            if not isinstance(chk, str) or not chk.strip():
                c.add(mf.line("checks", i), "each check must be a non-empty text")
            elif len(" ".join(chk.split())) > F.MAX_CHECK_CHARS:
                c.add(mf.line("checks", i), f"check is {len(chk)} characters; at most {F.MAX_CHECK_CHARS}")
            else:
                checks.append(" ".join(chk.split()))
    refs_raw = d.get("references") or []
    refs: list[F.Reference] = []
    if not isinstance(refs_raw, list):
        c.add(mf.line("references"), "'references' must be a list")
        refs_raw = []
    if len(refs_raw) > F.MAX_REFERENCES_PER_STATE:
        c.add(mf.line("references"), f"{len(refs_raw)} references; at most {F.MAX_REFERENCES_PER_STATE}")
    for i, raw in enumerate(refs_raw):
        r = _reference(c, skill, state_rel, i, raw)
        if r is not None:
            refs.append(r)
    for ln, msg in wording_problems(holds + "\n" + "\n".join(checks)):
        c.add(mf.line("holds") if ln == 0 else mf.line("checks", ln - 1), msg)
    if len(problems) > n0:
        return None
    return F.StateCard(sid, holds, tuple(checks), tuple(refs), mf.body.strip())


def _sections(c: _Checker) -> dict[str, str]:
    mf = c.mf
    rows = mf.body.split("\n")
    sections: dict[str, list[str]] = {}
    heads: dict[str, int] = {}
    current: str | None = None
    in_unknown = False  # the lines under an unknown heading were reported with it
    for i, row in enumerate(rows):
        line = mf.body_line + i
        m = _HEADING.match(row)
        if m and len(m.group(1)) == 2:
            title = m.group(2).strip().title()
            known = F.REQUIRED_SECTIONS + F.OPTIONAL_SECTIONS
            if title not in known:
                c.add(line, f"unknown section '## {m.group(2)}'; the sections are: {', '.join(known)}")
                current, in_unknown = None, True
                continue
            if title in sections:
                c.add(line, f"section '## {title}' appears twice (first at line {heads[title]})")
            current, heads[title] = title, line
            sections[title] = []
        elif current is not None:
            sections[current].append(row)
        elif row.strip() and not in_unknown and not (m and len(m.group(1)) == 1):
            c.add(line, "text before the first '## ' section; only a '# Title' line may come first")
    for title in F.REQUIRED_SECTIONS:
        if title not in sections:
            c.add(mf.body_line, f"missing section '## {title}'")
    out = {}
    for title, body in sections.items():
        text = "\n".join(body).strip()
        if not text:
            c.add(heads[title], f"section '## {title}' is empty")
        elif len(text) > F.MAX_SECTION_CHARS:
            c.add(heads[title], f"section '## {title}' is {len(text)} characters; at most {F.MAX_SECTION_CHARS}")
        for ln, msg in wording_problems("\n".join(body)):
            c.add(heads[title] + 1 + ln, msg)
        out[title] = text
    if len(mf.body.strip()) > F.MAX_BODY_CHARS:
        c.add(mf.body_line, f"the skill text is {len(mf.body.strip())} characters; at most {F.MAX_BODY_CHARS}")
    return out


def parse_skill(folder: Path | RecordedFolder, problems: list[Problem]) -> F.Skill | None:
    """One skill folder; ``None`` (with problems added) when anything in it is broken.

    Raises:
        RecordedDataError: When a file of the skill, or a path one of them names, is refused (see
            :mod:`waa.skills.recorded`); nothing of the skill is returned then.
    """
    skill = folder if isinstance(folder, RecordedFolder) else open_folder(folder)
    opened = _open(skill, F.SKILL_FILE, "skill", problems)
    if opened is None:
        return None
    mf, c, d, n0 = opened
    c.unknown_keys(d, SKILL_FIELDS)
    name = c.ident(d, "name")
    folder_name = skill.given.name
    if name and name != folder_name:
        c.add(mf.line("name"), f"name {name!r} must equal the folder name {folder_name!r}")
    description = c.text(d, "description", F.MAX_DESCRIPTION_CHARS)
    when = c.text(d, "when_to_use", F.MAX_WHEN_CHARS)
    version = d.get("version")
    if not isinstance(version, int | float | str) or isinstance(version, bool) or not str(version).strip():
        c.add(mf.line("version"), "missing or empty field 'version' (e.g. 1 or '1.2')")
    provenance = d.get("provenance")
    if not isinstance(provenance, dict) or provenance.get("source") not in F.PROVENANCE_SOURCES:
        c.add(mf.line("provenance"), f"'provenance' needs 'source: ' one of {', '.join(F.PROVENANCE_SOURCES)}")
        provenance = {}
    for _ln, msg in wording_problems(when):
        c.add(mf.line("when_to_use"), msg)
    sections = _sections(c)
    states: dict[str, F.StateCard] = {}
    if skill.path(F.STATES_DIR, "states folder", must_exist=False).is_dir():
        subs = state_names(skill)
        sdir = Path(skill.name(F.STATES_DIR))
        if len(subs) > F.MAX_STATES:
            problems.append(Problem(sdir, 0, f"{len(subs)} states; at most {F.MAX_STATES}"))
        seen: dict[str, Path] = {}
        for sub in subs[: F.MAX_STATES]:
            card = parse_state(skill, sub, problems)
            if card is None:
                continue
            states[card.id] = card
            here = sdir / sub / F.STATE_FILE
            for r in card.references:
                if r.id in seen:
                    problems.append(Problem(here, 0, f"reference id {r.id!r} is also used in {seen[r.id]}"))
                seen[r.id] = here
    if len(problems) > n0:
        return None
    return F.Skill(name, description, when, str(version), dict(provenance), sections, mf.body, states, skill.given)


def state_names(skill: RecordedFolder) -> list[str]:
    """Names of the state folders under ``states/`` (links out of the skill refused)."""
    sdir = skill.path(F.STATES_DIR, "states folder")
    return sorted(e.name for e in os.scandir(sdir) if skill.path(f"{F.STATES_DIR}/{e.name}").is_dir())


def load_skill(folder: str | Path) -> F.Skill:
    """A skill folder, fully validated.

    Raises:
        SkillValidationError: With every problem found; nothing is returned half-checked.
        RecordedDataError: When a file of the skill, or a path one of them names, is refused.
    """
    problems: list[Problem] = []
    rf = open_folder(folder)
    check_tree(rf)
    skill = parse_skill(rf, problems)
    if problems or skill is None:
        raise SkillValidationError(f"skill {folder}", problems)
    return skill
