"""What a tool answers: a short message for the pilot plus structured data for the harness."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any


@dataclass
class Feedback:
    """The answer to one tool call.

    Attributes:
        ok: Whether the call did what it was asked (a refusal or failure is ``False``).
        message: Text shown to the pilot; short, factual, actionable on failure.
        data: Structured results (ids, positions, plan length) for the harness and traces.
        moved_robot: Whether the physical robot moved (or its gripper acted) during the call.
    """

    ok: bool
    message: str
    data: dict[str, Any] = field(default_factory=dict)
    moved_robot: bool = False

    @classmethod
    def refused(cls, message: str, **data: Any) -> Feedback:
        """A call that was not carried out (nothing moved)."""
        return cls(ok=False, message=message, data=dict(data), moved_robot=False)

    def to_record(self) -> dict[str, Any]:
        """JSON-able form for traces (``data`` is converted by the trace writer)."""
        return {"ok": self.ok, "message": self.message, "data": self.data, "moved_robot": self.moved_robot}
