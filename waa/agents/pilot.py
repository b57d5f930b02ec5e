"""The pilot interface: whatever chooses one tool call per turn (a model, a script, a person)."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from waa.models.coordinates import CoordinateProfile
from waa.registry import Registry
from waa.tools import Feedback
from waa.workspace.canvas import Canvas


class PilotError(Exception):
    """The pilot could not produce a call (e.g. its endpoint stayed down); ends the episode."""


class PilotHandover(Exception):
    """Someone else pilots from this turn on: the episode ends here and a branch continues it.

    Raised from :meth:`Pilot.act` before a call is made (a person took over from an agent, or
    handed back to it). The episode is recorded as ``terminated_by: handed_over`` with its final
    state and session, so :func:`waa.episode.branch_episode` can continue at the very turn.

    Attributes:
        to: Who continues: ``human`` or an agent pilot's registry name.
    """

    def __init__(self, to: str, reason: str) -> None:
        super().__init__(reason)
        self.to = to


@dataclass(frozen=True)
class SkillImage:
    """A skill's reference image the main agent is shown itself (inline skill mode).

    Attributes:
        label: What it is, as written above the image (reference id, state, polarity, panel, caption).
        image: The image (H, W, 3).
    """

    label: str
    image: NDArray[np.uint8]


@dataclass
class PilotView:
    """What a pilot is given each turn.

    Attributes:
        turn: 1-based main-agent turn.
        instruction: The task's goal in words.
        context: CONTROL MEMORY, PENDING ACTION, latest feedback, references, budgets.
        canvas: This turn's Canvas (image + per-panel calibration).
        profile: How Canvas coordinates are written in drags.
        coordinate_text: The sentence describing ``profile`` to a model.
        tools: The function schemas (OpenAI ``tools`` format).
        feedback: Answer to the previous call (``None`` on the first turn).
        skills: The skill catalogue (``- name: description`` lines), ``""`` without a skill library.
        skill_mode: How a consulted skill reaches the pilot: ``agent`` (a Skill Agent's guidance) or
            ``inline`` (its text and reference images in the pilot's own context).
        skill_images: The reference images of the active inline skill, shown before the Canvas.
    """

    turn: int
    instruction: str
    context: str
    canvas: Canvas
    profile: CoordinateProfile
    coordinate_text: str
    tools: list[dict[str, Any]]
    feedback: Feedback | None = None
    skills: str = ""
    skill_mode: str = "agent"
    skill_images: list[SkillImage] = field(default_factory=list)

    @property
    def image(self) -> NDArray[np.uint8]:
        return self.canvas.image


@dataclass
class PilotAction:
    """One tool call, with the pilot's own words (``OBSERVED: … INTENT: …``) and usage.

    Attributes:
        name: Tool name (``no_function_call`` / ``several_function_calls`` for a malformed reply).
        arguments: JSON text or decoded object, as the model sent it.
        text: The pilot's words beside the call.
        usage: Model usage of the decision.
        format_error: Set when the reply broke the one-call format: nothing is run, and this
            message is the turn's feedback and control-memory entry.
        detail: What the malformed reply held (the several calls, the undecodable block).
    """

    name: str
    arguments: dict[str, Any] | str
    text: str = ""
    usage: dict[str, Any] = field(default_factory=dict)
    format_error: str | None = None
    detail: dict[str, Any] = field(default_factory=dict)


class Pilot(ABC):
    """Chooses the next tool call from a :class:`PilotView`."""

    name: str = ""

    def reset(self, instruction: str) -> None:
        """A new episode starts with this instruction."""

    @abstractmethod
    def act(self, view: PilotView) -> PilotAction:
        """The next call (raise :class:`PilotError` when none can be produced)."""

    def resume(self, history: list[tuple[str, dict[str, Any], Feedback]], view: PilotView) -> bool:
        """Catch up with a branched episode before its first turn.

        Args:
            history: ``(tool, arguments, feedback)`` of every turn before the branch point.
            view: The first view of the branch (the restored state).

        Returns:
            Whether the pilot now continues where the recorded one left off; ``False`` (the
            default) means it starts afresh from the restored state, as a model does (its
            control context already holds the history).
        """
        return False

    def describe(self) -> dict[str, Any]:
        """Identity for traces (name, model, endpoint …)."""
        return {"name": self.name}

    def close(self) -> None:
        """Release connections."""


class UnknownPilotError(KeyError):
    """No pilot is registered under that name (the message lists the registered ones)."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


#: Every pilot by name; the built-in ones register on first lookup.
PILOTS: Registry[Pilot] = Registry(
    "pilot", UnknownPilotError, ("waa.agents.main_agent", "waa.agents.scripted.pilot", "waa.agents.human")
)


def register_pilot(name: str):
    """Class decorator: make a pilot available to :func:`make_pilot` by ``name``."""

    def deco(cls):
        cls.name = name
        return PILOTS.register(cls)

    return deco


def pilot_names() -> list[str]:
    return PILOTS.names()


def make_pilot(name: str, **options: Any) -> Pilot:
    """Build pilot ``name`` with its keyword options."""
    return PILOTS.get(name)(**options)
