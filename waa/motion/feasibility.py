"""Feasibility reports: a reason code a program can branch on and a message a pilot can read.

The message names what stands in the way in words; :meth:`Feasibility.to_dict` adds the same
facts as data a program can branch on -- where it failed, how far a straight line got, the
contacts the message lists by their simulator names (privileged, under
:data:`~waa.perception.grounding.sim_names.PRIVILEGED_KEY`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

from waa.motion.collision import Contact, ranked_contacts
from waa.perception.grounding.sim_names import PRIVILEGED_KEY


class Reason(StrEnum):
    """Why a target or plan is (in)feasible."""

    OK = "ok"
    UNREACHABLE = "unreachable"  # IK stalled away from the target pose
    JOINT_LIMIT = "joint_limit"  # IK stalled against a joint limit
    TARGET_IN_COLLISION = "target_in_collision"  # every IK solution collides
    START_IN_COLLISION = "start_in_collision"  # the robot's current configuration collides
    PLANNING_FAILED = "planning_failed"  # no collision-free path (or approach) found
    EXPIRED = "expired"  # the robot or scene moved since the plan was made


@dataclass
class Feasibility:
    """Outcome of solving and planning a target.

    Attributes:
        ok: True only when an executable, densely re-checked plan exists.
        reason: Machine-readable :class:`Reason`.
        message: One or two sentences for the pilot (what failed and with what).
        contacts: Offending contacts, when a collision is the reason.
        details: Numbers behind the verdict (IK residuals, planning times, ...) and where it failed:
            ``stage`` (``prepose``: at the pre-pose of an approach; ``already_resting``: a lowering whose
            held object already rests on its support), ``collides_after_pct`` (the share of a straight
            line that was free, as the message says it), ``out_of_reach`` (an IK solve found the pose
            out of reach: within the arm's reach, but no solution).
        listed: The contacts the message lists; ``None``: those :func:`~waa.motion.collision.ranked_contacts`
            picks from ``contacts`` (what :func:`~waa.motion.collision.describe_contacts` lists).
    """

    ok: bool
    reason: Reason
    message: str
    contacts: list[Contact] = field(default_factory=list)
    details: dict[str, Any] = field(default_factory=dict)
    listed: list[Contact] | None = None

    @classmethod
    def success(cls, message: str = "feasible: a collision-free plan is ready", **details: Any) -> Feasibility:
        return cls(True, Reason.OK, message, [], dict(details))

    @classmethod
    def failure(
        cls,
        reason: Reason,
        message: str,
        contacts: list[Contact] | None = None,
        listed: list[Contact] | None = None,
        **details: Any,
    ) -> Feasibility:
        if reason is Reason.OK:
            raise ValueError("a failure needs a reason other than OK")
        return cls(False, reason, message, list(contacts or []), dict(details), listed)

    def listed_contacts(self) -> list[Contact]:
        """The contacts :attr:`message` lists (see :attr:`listed`)."""
        return ranked_contacts(self.contacts) if self.listed is None else list(self.listed)

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly form (for feedback and traces); the simulator names of the contacts the
        message lists are under :data:`~waa.perception.grounding.sim_names.PRIVILEGED_KEY`."""
        return {
            "ok": self.ok,
            "reason": self.reason.value,
            "message": self.message,
            "stage": self.details.get("stage"),
            "collides_after_pct": self.details.get("collides_after_pct"),
            "out_of_reach": bool(self.details.get("out_of_reach", False)),
            PRIVILEGED_KEY: {"contacts": [c.to_record() for c in self.listed_contacts()]},
        }
