"""Feasibility reports: a reason code a program can branch on and a message a pilot can read."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

from waa.motion.collision import Contact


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
        details: Numbers behind the verdict (IK residuals, planning times, ...).
    """

    ok: bool
    reason: Reason
    message: str
    contacts: list[Contact] = field(default_factory=list)
    details: dict[str, Any] = field(default_factory=dict)

    @classmethod
    def success(cls, message: str = "feasible: a collision-free plan is ready", **details: Any) -> Feasibility:
        return cls(True, Reason.OK, message, [], dict(details))

    @classmethod
    def failure(
        cls, reason: Reason, message: str, contacts: list[Contact] | None = None, **details: Any
    ) -> Feasibility:
        if reason is Reason.OK:
            raise ValueError("a failure needs a reason other than OK")
        return cls(False, reason, message, list(contacts or []), dict(details))

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly form (for feedback and traces)."""
        return {
            "ok": self.ok,
            "reason": self.reason.value,
            "message": self.message,
            "contacts": [c.describe() for c in self.contacts],
        }
