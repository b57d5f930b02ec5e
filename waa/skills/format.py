"""The skill package format: a folder per skill.

::

    <skill>/SKILL.md                    front matter + procedure sections
    <skill>/states/<state>/STATE.md     one key-state card: what holds, outcome checks, references
    <skill>/states/<state>/<ref>.png    a reference image: a Canvas panel cropped from a trace
    <skill>/states/<state>/<ref>.json   that panel's name, rectangle and camera calibration

``SKILL.md`` front matter: ``name`` (the folder's name), ``description`` (one sentence, shown
in the main agent's catalogue), ``when_to_use``, ``version`` and ``provenance`` (``source``:
seed | demonstration | teaching | edited, plus free keys). The body holds the sections
``## Approach``, ``## Align``, ``## Verify``, ``## Recover`` (and optionally ``## Notes``):
relations between gripper, object and target rather than per-object parameters, numbers
only as tentative ranges.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

SKILL_FILE = "SKILL.md"
STATE_FILE = "STATE.md"
STATES_DIR = "states"

REQUIRED_SECTIONS = ("Approach", "Align", "Verify", "Recover")
OPTIONAL_SECTIONS = ("Notes",)
PROVENANCE_SOURCES = ("seed", "demonstration", "teaching", "edited")
POLARITIES = ("positive", "negative")

MAX_DESCRIPTION_CHARS = 200
MAX_WHEN_CHARS = 500
MAX_SECTION_CHARS = 1200
MAX_BODY_CHARS = 5000
MAX_HOLDS_CHARS = 300
MAX_CHECK_CHARS = 200
MAX_CHECKS = 4
MAX_CAPTION_CHARS = 200
MAX_STATES = 8
MAX_REFERENCES_PER_STATE = 6
MAX_IMAGE_BYTES = 2_000_000


@dataclass(frozen=True)
class Reference:
    """One reference image of a state card.

    Attributes:
        id: Unique within the skill (the Skill Agent selects it by this id).
        image: The PNG file.
        polarity: ``positive`` (the state as it should look) or ``negative`` (a failure to tell apart).
        panel: Canvas panel it was cropped from (``now``, ``contact_front`` ...).
        calibration: JSON file with the panel's rectangle and camera.
        caption: What the image shows, in words.
        source: Where it came from (``run``, ``turn``), if captured from a trace.
    """

    id: str
    image: Path
    polarity: str
    panel: str
    calibration: Path
    caption: str = ""
    source: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class StateCard:
    """A key state of a skill: what holds in it and how to check it from the views."""

    id: str
    holds: str
    checks: tuple[str, ...]
    references: tuple[Reference, ...] = ()
    notes: str = ""


@dataclass(frozen=True)
class Skill:
    """A validated skill (only :func:`waa.skills.parse.load_skill` builds one).

    Attributes:
        name: Skill id (the folder's name).
        description: One sentence for the catalogue.
        when_to_use: Applicability conditions.
        version: The skill's own version.
        provenance: Where it came from (``source`` and free keys).
        sections: Section title -> text, in file order.
        body: The Markdown body exactly as written.
        states: Key-state cards by id, in folder order.
        folder: Where it lives.
    """

    name: str
    description: str
    when_to_use: str
    version: str
    provenance: dict[str, Any]
    sections: dict[str, str]
    body: str
    states: dict[str, StateCard]
    folder: Path

    @property
    def text(self) -> str:
        """The full text the main agent receives: heading, conditions and the body verbatim."""
        return f"SKILL {self.name} (version {self.version})\nWhen to use: {self.when_to_use}\n{self.body.strip()}"

    def references(self) -> dict[str, tuple[StateCard, Reference]]:
        """Every reference image by id, with its state."""
        return {r.id: (s, r) for s in self.states.values() for r in s.references}
