"""Where a model lives and how to talk to it: endpoint, key, limits, image encoding, prices.

Values come from flags first, then environment variables:

* ``WAA_MODEL`` — model name; ``WAA_BASE_URL`` — endpoint (``None``: OpenAI's own);
* the API key from the variable named by ``api_key_env``, else ``WAA_API_KEY``, else
  ``GEMINI_API_KEY`` for Gemini's OpenAI-compatible endpoint, else ``OPENAI_API_KEY``;
  a server on this machine (``localhost``/``127.*``) needs none.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, fields
from typing import Any
from urllib.parse import urlparse

from waa.models.errors import ModelConfigError

GEMINI_HOST = "generativelanguage.googleapis.com"
IMAGE_FORMATS = ("png", "jpeg", "webp")


@dataclass(frozen=True)
class ModelConfig:
    """One model endpoint.

    Attributes:
        model: Model name as the endpoint knows it (``gemini-2.5-flash``, ``gpt-4.1``, ``qwen2.5-vl``).
        base_url: Endpoint root ending in ``/v1`` (or Gemini's ``.../v1beta/openai/``); ``None`` for OpenAI.
        api_key_env: Name of the environment variable holding the key (overrides the defaults).
        api_key: The key itself (never written to traces); normally left ``None``.
        timeout_s: Per-call timeout (connect + read), seconds.
        max_retries: Retries after the first attempt on 429 / 5xx / timeouts / connection errors.
        backoff_s: First retry delay; doubled per retry.
        max_backoff_s: Longest wait between attempts, also the cap on a server's Retry-After.
        temperature: Sampling temperature (``None``: the endpoint's default).
        max_tokens: Most output tokens per reply (thinking models spend part of it on reasoning).
        tool_choice: ``auto`` (widely supported), ``required``, or ``none`` to omit the field.
        image_format: How the Canvas is encoded: ``png`` (lossless), ``jpeg`` or ``webp``.
        image_quality: Quality for lossy formats (1-100).
        image_max_side: Downscale images whose longer side exceeds this (px); ``None`` keeps them.
        price_input_per_mtok: Price per million input tokens (USD) for cost accounting.
        price_output_per_mtok: Price per million output tokens (USD).
    """

    model: str
    base_url: str | None = None
    api_key_env: str | None = None
    api_key: str | None = None
    timeout_s: float = 120.0
    max_retries: int = 4
    backoff_s: float = 1.0
    max_backoff_s: float = 60.0
    temperature: float | None = None
    max_tokens: int | None = 4096
    tool_choice: str = "auto"
    image_format: str = "png"
    image_quality: int = 90
    image_max_side: int | None = None
    price_input_per_mtok: float | None = None
    price_output_per_mtok: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.model, str) or not self.model.strip():
            raise ModelConfigError("no model name: pass --model NAME or set WAA_MODEL")
        if not self.timeout_s > 0:
            raise ModelConfigError(f"timeout_s must be positive, got {self.timeout_s}")
        if self.max_retries < 0 or self.backoff_s < 0 or self.max_backoff_s < 0:
            raise ModelConfigError("max_retries, backoff_s and max_backoff_s must be >= 0")
        if self.image_format not in IMAGE_FORMATS:
            raise ModelConfigError(f"image_format must be one of {IMAGE_FORMATS}, got {self.image_format!r}")
        if not 1 <= self.image_quality <= 100:
            raise ModelConfigError(f"image_quality must be in [1, 100], got {self.image_quality}")
        if self.image_max_side is not None and self.image_max_side < 64:
            raise ModelConfigError(f"image_max_side must be >= 64 px, got {self.image_max_side}")
        if self.tool_choice not in ("auto", "required", "none"):
            raise ModelConfigError(f"tool_choice must be auto, required or none, got {self.tool_choice!r}")
        if self.max_tokens is not None and self.max_tokens < 16:
            raise ModelConfigError(f"max_tokens must be >= 16, got {self.max_tokens}")

    @classmethod
    def from_env(
        cls, model: str | None = None, base_url: str | None = None, api_key_env: str | None = None, **kw: Any
    ) -> ModelConfig:
        """Flags first (non-``None`` arguments), then ``WAA_MODEL`` / ``WAA_BASE_URL``."""
        model = model or os.environ.get("WAA_MODEL", "")
        base_url = base_url or os.environ.get("WAA_BASE_URL") or None
        return cls(model=model, base_url=base_url, api_key_env=api_key_env, **kw)

    @property
    def is_local(self) -> bool:
        """Whether the endpoint is a server on this machine (no key needed)."""
        if not self.base_url:
            return False
        host = urlparse(self.base_url).hostname or ""
        return host == "localhost" or host.startswith("127.") or host == "::1"

    def resolve_api_key(self) -> str:
        """The key to send (see the module docstring for the order).

        Raises:
            ModelConfigError: When no key is found for a remote endpoint.
        """
        if self.api_key:
            return self.api_key
        if self.api_key_env:
            key = os.environ.get(self.api_key_env, "")
            if not key:
                raise ModelConfigError(f"the API key variable {self.api_key_env} is not set")
            return key
        gemini = bool(self.base_url) and GEMINI_HOST in str(self.base_url)
        names = ["WAA_API_KEY"] + (["GEMINI_API_KEY"] if gemini else []) + ["OPENAI_API_KEY"]
        for name in names:
            if os.environ.get(name):
                return os.environ[name]
        if self.is_local:
            return "EMPTY"  # vLLM / Ollama / LM Studio accept any key
        raise ModelConfigError(
            f"no API key for {self.base_url or 'the OpenAI API'}: set {' or '.join(names)}, "
            "or name the variable with --api-key-env"
        )

    def cost(self, input_tokens: int, output_tokens: int) -> float | None:
        """USD for one call, or ``None`` when prices are not configured."""
        if self.price_input_per_mtok is None or self.price_output_per_mtok is None:
            return None
        return (input_tokens * self.price_input_per_mtok + output_tokens * self.price_output_per_mtok) / 1e6

    def describe(self) -> dict[str, Any]:
        """Identity for traces, without the key."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name != "api_key"}
