"""The ``openai`` pilot: a VLM behind an OpenAI-compatible endpoint chooses each tool call (eq. 1).

Every turn is one stateless request ``u_t ~ pi(. | g, C_t, m_t)``: the system prompt
(workspace rules and the coordinate profile), then one user message with the task ``g``,
the control context ``m_t`` (CONTROL MEMORY, PENDING ACTION, feedback, references) and the
latest Canvas ``C_t`` only. Earlier Canvases are never resent; what happened before
reaches the model through the control memory and a one-line note of its own last intent.

Malformed replies (decided here, and recorded in the trace):

* no call, or several calls: nothing runs. The turn is recorded as a refused pseudo-call
  (``no_function_call`` / ``several_function_calls``, the calls sent kept as arguments),
  so it counts against the turn budget; the next prompt says what was wrong.
* an unknown function or malformed arguments: passed to the harness as sent, which refuses
  it with a precise message (no handler runs); that message is the next turn's feedback.
* no retry within the turn: a model that keeps failing the format spends its own budget.
"""

from __future__ import annotations

import json
from typing import Any

from waa.agents.main_prompt import ANSWER_FORMATS, build_messages, call_only
from waa.agents.pilot import Pilot, PilotAction, PilotView, register_pilot
from waa.config_codec import ConfigError
from waa.models.client import ChatBackend
from waa.models.config import ModelConfig
from waa.models.tool_calls import ModelReply

NO_CALL = "no_function_call"
SEVERAL_CALLS = "several_function_calls"
_INTENT_CHARS = 240


def _intent(text: str) -> str:
    for line in text.splitlines():
        if line.strip().upper().startswith("INTENT:"):
            return " ".join(line.split(":", 1)[1].split())[:_INTENT_CHARS]
    return ""


def _malformed(action: PilotAction, reply: ModelReply, view: PilotView) -> bool:
    """Whether the reply broke the format: no or several calls, an unknown name, undecodable arguments."""
    if action.name in (NO_CALL, SEVERAL_CALLS) or reply.calls[0].error:
        return True
    if action.name not in {t["function"]["name"] for t in view.tools}:
        return True
    if isinstance(action.arguments, str) and action.arguments.strip():
        try:
            return not isinstance(json.loads(action.arguments), dict)
        except json.JSONDecodeError:
            return True
    return False


@register_pilot("openai")
class OpenAIPilot(Pilot):
    """A model behind an OpenAI-compatible endpoint as the main agent (see the module docstring).

    Args:
        config: The model endpoint; built from ``model`` / ``base_url`` / ``api_key_env`` and the
            environment when omitted.
        model: Model name (else ``WAA_MODEL``).
        base_url: Endpoint (else ``WAA_BASE_URL``; ``None`` = OpenAI).
        api_key_env: Variable holding the key.
        backend: A pre-built :class:`ChatBackend` (tests).
        answer_format: ``reasoned`` (OBSERVED / INTENT, then one call) or ``call`` (the call alone: the
            prompt a student distilled on call-only targets was trained on); ``--pilot-option answer_format=call``.
    """

    def __init__(
        self,
        config: ModelConfig | None = None,
        model: str | None = None,
        base_url: str | None = None,
        api_key_env: str | None = None,
        backend: ChatBackend | None = None,
        answer_format: str = "reasoned",
    ) -> None:
        if answer_format not in ANSWER_FORMATS:
            raise ConfigError(
                f"pilot option answer_format must be one of {', '.join(ANSWER_FORMATS)}, got {answer_format!r}"
            )
        self.answer_format = answer_format
        self.config = config or ModelConfig.from_env(model, base_url, api_key_env)
        self.backend = backend or ChatBackend(self.config)
        self._note = ""
        self._last_intent = ""
        self.format_errors = 0

    def describe(self) -> dict[str, Any]:
        out = {"name": self.name, "kind": "vlm", "answer_format": self.answer_format, **self.config.describe()}
        return out

    def reset(self, instruction: str) -> None:
        self._note, self._last_intent, self.format_errors = "", "", 0

    def act(self, view: PilotView) -> PilotAction:
        b = self.backend
        note = call_only(self._note) if self.answer_format == "call" else self._note
        messages = build_messages(
            view, b.image_part(view.image), note, self._last_intent, b.image_part, answer=self.answer_format
        )
        reply = self.backend.complete(messages, view.tools, role="main")
        action = self._interpret(reply)
        bad = _malformed(action, reply, view)
        self.format_errors += int(bad)
        self._last_intent = _intent(reply.text) or self._last_intent
        action.usage = {**reply.usage, "format_errors": int(bad)}
        return action

    def _interpret(self, reply: ModelReply) -> PilotAction:
        text = reply.text
        if not reply.calls:
            self._note = (
                "your previous reply contained no function call, so nothing was done. Write OBSERVED / INTENT, "
                "then call exactly one of the listed functions."
            )
            return PilotAction(NO_CALL, {}, text, format_error="your reply contained no function call; nothing was run")
        if len(reply.calls) > 1:
            names = ", ".join(c.name or "?" for c in reply.calls)
            self._note = (
                f"your previous reply made {len(reply.calls)} function calls ({names}); none was run. "
                "Make exactly one call per turn."
            )
            return PilotAction(
                SEVERAL_CALLS,
                {},
                text,
                format_error=f"your reply made {len(reply.calls)} function calls ({names}); none was run",
                detail={"calls": [c.to_record() for c in reply.calls]},
            )
        call = reply.calls[0]
        self._note = ""
        if call.error:  # a <tool_call> block whose JSON did not decode: the dispatcher reports it
            self._note = f"{call.error}; write the call as valid JSON."
            raw = call.arguments if isinstance(call.arguments, str) else json.dumps(call.arguments)
            if not call.name:
                return PilotAction(
                    NO_CALL, {}, text, format_error=f"{call.error}; nothing was run", detail={"raw": raw}
                )
            return PilotAction(call.name, raw, text)
        return PilotAction(call.name, call.arguments, text)

    def close(self) -> None:
        self.backend.close()
