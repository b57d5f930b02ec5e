"""Chat completions with tools and images through the ``openai`` SDK, with retries and usage.

Works with any OpenAI-compatible endpoint (OpenAI, Gemini's compatible endpoint, vLLM,
SGLang, Ollama, LM Studio). The SDK's own retries are off: this module retries 429, 5xx,
timeouts and connection errors itself, honouring ``Retry-After`` (seconds or an HTTP date,
also ``retry-after-ms``), so that every attempt is counted and a dead endpoint ends the
episode with a clear :class:`~waa.models.errors.EndpointError` instead of hanging.
"""

from __future__ import annotations

import base64
import email.utils
import io
import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from PIL import Image

from waa.models.config import ModelConfig
from waa.models.errors import EndpointError
from waa.models.tool_calls import ModelReply, parse_message
from waa.models.transcript import ModelCall, active

_MIME = {"png": "image/png", "jpeg": "image/jpeg", "webp": "image/webp"}
_RETRY_STATUS = {408, 409, 429}


def encode_image(image: NDArray[np.uint8], config: ModelConfig) -> str:
    """A ``data:`` URL of ``image`` (H, W, 3) in the configured format and size."""
    config = config.filled()
    img = Image.fromarray(np.asarray(image, dtype=np.uint8))
    if config.image_max_side and max(img.size) > config.image_max_side:
        s = config.image_max_side / max(img.size)
        img = img.resize((max(1, round(img.width * s)), max(1, round(img.height * s))), Image.LANCZOS)
    buf = io.BytesIO()
    if config.image_format == "png":
        img.save(buf, "PNG", compress_level=3)
    else:
        img.save(buf, config.image_format.upper(), quality=config.image_quality)
    return f"data:{_MIME[config.image_format]};base64,{base64.b64encode(buf.getvalue()).decode('ascii')}"


def image_part(image: NDArray[np.uint8], config: ModelConfig) -> dict[str, Any]:
    """A user-message content part carrying ``image``."""
    return {"type": "image_url", "image_url": {"url": encode_image(image, config)}}


def retry_after_s(headers: Any) -> float | None:
    """Seconds a server asked us to wait (``retry-after-ms``, ``Retry-After`` seconds or date)."""
    if headers is None:
        return None
    ms = headers.get("retry-after-ms")
    if ms:
        try:
            return max(0.0, float(ms) / 1000.0)
        except ValueError:
            pass
    value = headers.get("retry-after")
    if not value:
        return None
    try:
        return max(0.0, float(value))
    except ValueError:
        pass
    try:
        when = email.utils.parsedate_to_datetime(value)
    except (TypeError, ValueError):
        return None
    return max(0.0, when.timestamp() - time.time())


@dataclass
class UsageMeter:
    """Running totals over calls (an episode, or one sub-agent)."""

    calls: int = 0
    attempts: int = 0
    input_tokens: int = 0
    output_tokens: int = 0
    latency_s: float = 0.0
    cost_usd: float | None = None
    per_call: list[dict[str, float]] = field(default_factory=list)

    def add(self, usage: dict[str, float]) -> None:
        self.calls += 1
        self.attempts += int(usage.get("attempts", 1))
        self.input_tokens += int(usage.get("input_tokens", 0))
        self.output_tokens += int(usage.get("output_tokens", 0))
        self.latency_s += float(usage.get("latency_s", 0.0))
        if "cost_usd" in usage:
            self.cost_usd = (self.cost_usd or 0.0) + float(usage["cost_usd"])
        self.per_call.append(dict(usage))

    def totals(self) -> dict[str, float]:
        out: dict[str, float] = {
            "calls": self.calls,
            "attempts": self.attempts,
            "input_tokens": self.input_tokens,
            "output_tokens": self.output_tokens,
            "latency_s": round(self.latency_s, 3),
        }
        if self.cost_usd is not None:
            out["cost_usd"] = self.cost_usd
        return out


class _Unusable(Exception):
    """A 200 answer that is no chat completion (no choices, no message, not JSON): retried like a 5xx."""


class ChatBackend:
    """One model endpoint (see the module docstring).

    Every call is appended to the active :class:`~waa.models.transcript.Transcript` (if any)
    as a :class:`~waa.models.transcript.ModelCall`: the request exactly as sent, the reply,
    the usage or the error.

    Args:
        config: Endpoint, limits and image settings (settings it leaves ``None`` take their defaults).
        role: Who this backend speaks for in traces (``main``, ``imagination``, ``grounding`` ...).
        sleep: Waiting function between attempts (injectable for tests).
        client: A pre-built ``openai.OpenAI`` client (tests); built from ``config`` otherwise.
    """

    def __init__(
        self,
        config: ModelConfig,
        role: str = "main",
        sleep: Callable[[float], None] = time.sleep,
        client: Any | None = None,
    ) -> None:
        self.config = config.resolved()
        self.role = role
        self._sleep = sleep
        self.meter = UsageMeter()
        if client is None:
            import openai

            client = openai.OpenAI(
                api_key=self.config.resolve_api_key(),
                base_url=self.config.base_url,
                timeout=self.config.timeout_s,
                max_retries=0,
            )
        self.client = client
        #: Seconds waited before each retry of the latest call (for traces and tests).
        self.waits: list[float] = []

    def image_part(self, image: NDArray[np.uint8]) -> dict[str, Any]:
        return image_part(image, self.config)

    def complete(
        self, messages: list[dict[str, Any]], tools: list[dict[str, Any]] | None = None, role: str | None = None
    ) -> ModelReply:
        """One completion, retried on transient failures, recorded in the active transcript.

        Args:
            messages: The chat messages (images as ``data:`` URLs).
            tools: Function schemas (OpenAI ``tools`` format).
            role: Overrides the backend's ``role`` for this call's record.

        Raises:
            EndpointError: On a non-retryable HTTP error, or when every attempt failed.
        """
        kw = self._request(messages, tools)
        record = ModelCall.sent(role or self.role, self.config.model, self.config.base_url, kw)
        try:
            reply = self._complete(kw)
        except EndpointError as e:
            record.error = str(e)
            raise
        finally:
            transcript = active()
            if transcript is not None:
                transcript.add(record)
        record.reply = {
            "text": reply.raw_text,
            "calls": [c.to_record() for c in reply.calls],
            "finish_reason": reply.finish_reason,
        }
        record.usage = dict(reply.usage)
        return reply

    def _request(self, messages: list[dict[str, Any]], tools: list[dict[str, Any]] | None) -> dict[str, Any]:

        c = self.config
        kw: dict[str, Any] = {"model": c.model, "messages": messages}
        if tools:
            kw["tools"] = tools
            if c.tool_choice != "none":
                kw["tool_choice"] = c.tool_choice
        if c.temperature is not None:
            kw["temperature"] = c.temperature
        if c.max_tokens:  # 0: no limit sent
            kw["max_tokens"] = c.max_tokens
        return kw

    def _complete(self, kw: dict[str, Any]) -> ModelReply:
        import openai

        c = self.config
        self.waits = []
        last = ""
        t0 = time.monotonic()
        attempt, renamed = 0, False
        while True:
            wait = None
            try:
                resp = self.client.chat.completions.create(**kw)
                return self._reply(resp, attempt + 1, time.monotonic() - t0)
            except _Unusable as e:
                last = str(e)
            except (json.JSONDecodeError, openai.APIResponseValidationError) as e:
                last = f"the answer is not a chat completion ({type(e).__name__}: {str(e)[:120]})"
            except openai.APITimeoutError:
                last = f"no answer within {c.timeout_s:g} s"
            except openai.APIConnectionError as e:
                last = f"cannot connect ({e.__cause__ or e})"
            except openai.APIStatusError as e:
                status = e.status_code
                last = f"HTTP {status}: {_brief(e)}"
                if status == 400 and not renamed and "max_completion_tokens" in last and "max_tokens" in kw:
                    # newer OpenAI models renamed the output limit: switch once, at once
                    kw["max_completion_tokens"] = kw.pop("max_tokens")
                    renamed = True
                    continue
                if status < 500 and status not in _RETRY_STATUS:
                    raise EndpointError(f"model endpoint {self._where()} refused the request: {last}") from None
                wait = retry_after_s(getattr(e.response, "headers", None))
            if attempt == c.max_retries:
                break
            backoff = c.backoff_s * (2**attempt)
            delay = min(c.max_backoff_s, wait if wait is not None else backoff)
            self.waits.append(delay)
            self._sleep(delay)
            attempt += 1
        raise EndpointError(
            f"model endpoint {self._where()} stayed unavailable after {c.max_retries + 1} attempts; last error: {last}"
        )

    def _reply(self, resp: Any, attempts: int, latency: float) -> ModelReply:
        if isinstance(resp, str | bytes):  # some SDK paths hand back an undecodable body as text
            raise _Unusable(f"the answer is not JSON: {str(resp)[:80]!r}")
        if not getattr(resp, "choices", None):
            raise _Unusable("the answer has no choices")
        choice = resp.choices[0]
        if getattr(choice, "message", None) is None:
            raise _Unusable("the answer's first choice has no message")
        text, calls = parse_message(choice.message)
        u = getattr(resp, "usage", None)
        usage: dict[str, float] = {
            "model_calls": 1,
            "attempts": attempts,
            "input_tokens": int(getattr(u, "prompt_tokens", 0) or 0),
            "output_tokens": int(getattr(u, "completion_tokens", 0) or 0),
            "latency_s": round(latency, 4),
        }
        cost = self.config.cost(int(usage["input_tokens"]), int(usage["output_tokens"]))
        if cost is not None:
            usage["cost_usd"] = cost
        self.meter.add(usage)
        raw = choice.message.content if isinstance(choice.message.content, str) else text
        return ModelReply(text, calls, getattr(choice, "finish_reason", None), usage, raw_text=raw or "")

    def _where(self) -> str:
        return f"{self.config.base_url or 'OpenAI'} (model {self.config.model})"

    def close(self) -> None:
        close = getattr(self.client, "close", None)
        if callable(close):
            close()


def _brief(e: Any) -> str:
    body = getattr(e, "body", None)
    if isinstance(body, dict):
        err = body.get("error", body)
        msg = err.get("message") if isinstance(err, dict) else err
        if msg:
            return str(msg)[:300]
    return str(getattr(e, "message", e))[:300]
