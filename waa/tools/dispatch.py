"""Running one call: parse → validate → check references → bound handler → :class:`Feedback`.

Nothing a model sends can crash the episode: unknown tools, malformed JSON, invalid arguments,
expired or wrong-kind ids and handler refusals all come back as ``Feedback(ok=False, ...)``
with a message the pilot can act on, and none of them reaches a handler that moves the robot.
"""

from __future__ import annotations

import logging
import os
import traceback
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Protocol

from waa.models.arguments import parse_arguments
from waa.tools.errors import ToolArgumentError, ToolCallParseError, ToolRefusal
from waa.tools.feedback import Feedback
from waa.tools.registry import ToolRegistry

log = logging.getLogger(__name__)


def _strict() -> bool:
    """Under ``WAA_STRICT=1`` (set by the tests) a handler's exception is re-raised, not reported."""
    return os.environ.get("WAA_STRICT", "") not in ("", "0")


#: Longest raw-arguments text kept in a call record.
_RAW_LIMIT = 4000


class ReferenceChecker(Protocol):
    """Anything that can say why a reference id is not usable (``waa.workspace.references.References``)."""

    def refusal(self, ref_id: str, kind: str, tool: str) -> str | None:
        """``None`` if ``ref_id`` names a valid reference of ``kind``, else the reason for ``tool``."""
        ...


@dataclass
class ToolCall:
    """One call as the harness saw it, for control memory and traces.

    Attributes:
        name: Tool name as sent.
        raw_arguments: Arguments as sent (a JSON text or a decoded object).
        args: The validated arguments dataclass, or ``None`` if the call was refused before the handler.
        arguments: Stable JSON form of the validated arguments (``{}`` if refused early).
        tool_class: ``query``/``proposal``/``execution``, or ``None`` for an unknown tool.
        error: Why the call was refused before reaching the handler, else ``None``.
        status: ``ok`` / ``refused`` as the feedback says, ``format_error`` for a malformed reply
            (nothing was run), ``internal_error`` when the handler raised (a harness bug, never a
            refusal: ``traceback`` holds the cause).
        traceback: The handler's traceback for an ``internal_error``.
    """

    name: str
    raw_arguments: Any
    args: Any = None
    arguments: dict[str, Any] | None = None
    tool_class: str | None = None
    error: str | None = None
    status: str | None = None
    traceback: str | None = None

    def to_record(self) -> dict[str, Any]:
        raw = self.raw_arguments
        if not isinstance(raw, str | type(None)):
            raw = dict(raw) if isinstance(raw, Mapping) else repr(raw)
        if isinstance(raw, str) and len(raw) > _RAW_LIMIT:  # a runaway model must not bloat the trace
            raw = raw[:_RAW_LIMIT] + f"... ({len(raw)} characters)"
        return {
            "name": self.name,
            "arguments": self.arguments or {},
            "raw_arguments": raw,
            "class": self.tool_class,
            "error": self.error,
            "status": self.status,
            "traceback": self.traceback,
        }


def run_tool(
    registry: ToolRegistry,
    name: str,
    raw_args: str | Mapping[str, Any] | None,
    references: ReferenceChecker | None = None,
    reraise: bool | None = None,
) -> tuple[ToolCall, Feedback]:
    """Validate and carry out one call.

    Args:
        registry: The agent's registry (with handlers bound).
        name: Tool name from the model.
        raw_args: Arguments from the model: a JSON text or a decoded object.
        references: If given, every reference argument (``*_id`` of kind region/point/seed/action)
            is checked before the handler runs.
        reraise: Re-raise unexpected handler exceptions instead of reporting them (``None``: only under
            ``WAA_STRICT=1``, which the tests set, so a crash can never pass as a refusal).

    Returns:
        The call record (its ``status`` set) and the feedback.
    """
    call, fb = _run(registry, name, raw_args, references, reraise)
    call.status = call.status or ("ok" if fb.ok else "refused")
    return call, fb


def _run(
    registry: ToolRegistry,
    name: str,
    raw_args: str | Mapping[str, Any] | None,
    references: ReferenceChecker | None,
    reraise: bool | None,
) -> tuple[ToolCall, Feedback]:
    call = ToolCall(name=str(name), raw_arguments=raw_args)
    if name not in registry:
        call.error = registry.unknown_tool_message(str(name))
        return call, Feedback.refused(call.error)
    definition = registry[name]
    call.tool_class = definition.tool_class.value
    try:
        args = definition.validate(parse_arguments(raw_args))
    except ToolCallParseError as e:
        call.error = f"{name}: {str(e).rstrip('.')}. Expected {definition.signature}."
        return call, Feedback.refused(call.error)
    except ToolArgumentError as e:
        call.error = str(e)
        return call, Feedback.refused(call.error)
    call.args, call.arguments = args, definition.record(args)
    if references is not None:
        reasons = [r for _, ref, kind in definition.ref_args(args) if (r := references.refusal(ref, kind, name))]
        if reasons:
            call.error = f"{name}: " + "; ".join(reasons)
            return call, Feedback.refused(call.error)
    handler = registry.handler(name)
    if handler is None:
        call.error = f"{name} is not available in this harness (no handler is bound); nothing was done."
        return call, Feedback.refused(call.error)
    try:
        feedback = handler(args)
    except ToolRefusal as e:
        return call, Feedback.refused(f"{name}: {e}")
    except Exception as e:  # a handler bug must not end the episode; the trace keeps the cause
        if reraise or (reraise is None and _strict()):
            raise
        log.exception("handler of %s failed", name)
        cause = f"{type(e).__name__}: {e}"
        call.status, call.traceback = "internal_error", traceback.format_exc()
        # An execution tool may have moved part of the way: say so, so that proposals expire.
        return call, Feedback(
            ok=False,
            message=f"{name} failed inside the harness ({cause}); the call was not completed.",
            data={"internal_error": cause},
            moved_robot=definition.moves_robot,
        )
    if not isinstance(feedback, Feedback):
        if reraise:
            raise TypeError(f"handler of {name} returned {type(feedback).__name__}, not Feedback")
        return call, Feedback.refused(f"{name} failed inside the harness (its handler returned no feedback).")
    return call, feedback


def dispatch(
    registry: ToolRegistry,
    name: str,
    raw_args: str | Mapping[str, Any] | None,
    references: ReferenceChecker | None = None,
) -> Feedback:
    """Validate and carry out one call; only the feedback (see :func:`run_tool` for the call record)."""
    return run_tool(registry, name, raw_args, references)[1]
