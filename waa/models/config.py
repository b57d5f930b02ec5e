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


#: What an endpoint setting is when neither the role nor the main endpoint names it.
DEFAULTS: dict[str, Any] = {
    "timeout_s": 120.0,
    "max_retries": 4,
    "backoff_s": 1.0,
    "max_backoff_s": 60.0,
    "max_tokens": 4096,
    "tool_choice": "auto",
    "image_format": "png",
    "image_quality": 90,
}

#: Settings that belong to one model at one endpoint (never borrowed by a role that talks to another).
_PER_MODEL = ("price_in", "price_out")


@dataclass(frozen=True)
class ModelConfig:
    """One model endpoint: which model, where, the key's variable, and how to talk to it.

    The one endpoint type of the project. In the episode document every role has one
    (``models.main``, ``models.imagination`` …), where ``None`` means "as the main endpoint"
    (:meth:`over`); a backend works on the :meth:`resolved` form, where every ``None`` still left
    takes its value from :data:`DEFAULTS`. No key is ever part of it: keys come from the environment.

    Attributes:
        model: Model name as the endpoint knows it (``gemini-2.5-flash``, ``gpt-4.1``, ``qwen2.5-vl``).
        base_url: Endpoint root ending in ``/v1`` (or Gemini's ``.../v1beta/openai/``); ``None`` for OpenAI.
        api_key_env: Name of the environment variable holding the key (overrides the defaults).
        timeout_s: Per-call timeout (connect + read), seconds (default 120).
        max_retries: Retries after the first attempt on 429 / 5xx / timeouts / connection errors (default 4).
        backoff_s: First retry delay; doubled per retry (default 1).
        max_backoff_s: Longest wait between attempts, also the cap on a server's Retry-After (default 60).
        temperature: Sampling temperature (``None``: the endpoint's default).
        max_tokens: Most output tokens per reply (default 4096; ``0`` sends no limit). Thinking models
            spend part of it on reasoning.
        tool_choice: ``auto`` (default, widely supported), ``required``, or ``none`` to omit the field.
        image_format: How the Canvas is encoded: ``png`` (default, lossless), ``jpeg`` or ``webp``.
        image_quality: Quality for lossy formats (1-100, default 90).
        image_max_side: Downscale images whose longer side exceeds this (px); ``None`` keeps them.
        price_in: USD per million input tokens (cost accounting).
        price_out: USD per million output tokens.
    """

    model: str | None = None
    base_url: str | None = None
    api_key_env: str | None = None
    timeout_s: float | None = None
    max_retries: int | None = None
    backoff_s: float | None = None
    max_backoff_s: float | None = None
    temperature: float | None = None
    max_tokens: int | None = None
    tool_choice: str | None = None
    image_format: str | None = None
    image_quality: int | None = None
    image_max_side: int | None = None
    price_in: float | None = None
    price_out: float | None = None

    def __post_init__(self) -> None:
        if self.model is not None and (not isinstance(self.model, str) or not self.model.strip()):
            raise ModelConfigError(f"model must be a model name, got {self.model!r}")
        if self.timeout_s is not None and not self.timeout_s > 0:
            raise ModelConfigError(f"timeout_s must be positive, got {self.timeout_s}")
        for name in ("max_retries", "backoff_s", "max_backoff_s"):
            if getattr(self, name) is not None and getattr(self, name) < 0:
                raise ModelConfigError(f"{name} must be >= 0, got {getattr(self, name)}")
        if self.image_format is not None and self.image_format not in IMAGE_FORMATS:
            raise ModelConfigError(f"image_format must be one of {IMAGE_FORMATS}, got {self.image_format!r}")
        if self.image_quality is not None and not 1 <= self.image_quality <= 100:
            raise ModelConfigError(f"image_quality must be in [1, 100], got {self.image_quality}")
        if self.image_max_side is not None and self.image_max_side < 64:
            raise ModelConfigError(f"image_max_side must be >= 64 px, got {self.image_max_side}")
        if self.tool_choice is not None and self.tool_choice not in ("auto", "required", "none"):
            raise ModelConfigError(f"tool_choice must be auto, required or none, got {self.tool_choice!r}")
        if self.max_tokens is not None and self.max_tokens != 0 and self.max_tokens < 16:
            raise ModelConfigError(f"max_tokens must be >= 16 (or 0 for no limit), got {self.max_tokens}")
        for name in _PER_MODEL:
            if getattr(self, name) is not None and getattr(self, name) < 0:
                raise ModelConfigError(f"{name} must be >= 0, got {getattr(self, name)}")

    def over(self, main: ModelConfig) -> ModelConfig:
        """This role's endpoint with what it leaves ``None`` taken from the ``main`` endpoint.

        Two settings are never borrowed across endpoints: a role with a base URL of its own keeps the
        default key lookup rather than main's key variable (a key is not sent to another host), and
        prices are borrowed only by a role serving main's very model at main's endpoint.
        """
        own_url = self.base_url is not None and self.base_url != main.base_url
        own_model = self.model is not None and self.model != main.model
        out: dict[str, Any] = {}
        for f in fields(ModelConfig):
            value = getattr(self, f.name)
            borrow = not (f.name == "api_key_env" and own_url) and not (f.name in _PER_MODEL and (own_url or own_model))
            out[f.name] = getattr(main, f.name) if value is None and borrow else value
        return ModelConfig(**out)

    def filled(self) -> ModelConfig:
        """Every setting left ``None`` that has a default (:data:`DEFAULTS`) set to it."""
        out = {f.name: getattr(self, f.name) for f in fields(ModelConfig)}
        for name, value in DEFAULTS.items():
            if out[name] is None:
                out[name] = value
        return ModelConfig(**out)

    def resolved(self) -> ModelConfig:
        """:meth:`filled`, and sure to name a model: what a backend talks to.

        Raises:
            ModelConfigError: When no model is named.
        """
        if not self.model:
            raise ModelConfigError("no model name: pass --model NAME or set WAA_MODEL")
        return self.filled()

    @classmethod
    def from_env(
        cls, model: str | None = None, base_url: str | None = None, api_key_env: str | None = None, **kw: Any
    ) -> ModelConfig:
        """Flags first (non-``None`` arguments), then ``WAA_MODEL`` / ``WAA_BASE_URL``; :meth:`resolved`.

        Raises:
            ModelConfigError: When neither names a model.
        """
        model = model or os.environ.get("WAA_MODEL") or None
        base_url = base_url or os.environ.get("WAA_BASE_URL") or None
        return cls(model=model, base_url=base_url, api_key_env=api_key_env, **kw).resolved()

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
        if self.price_in is None or self.price_out is None:
            return None
        return (input_tokens * self.price_in + output_tokens * self.price_out) / 1e6

    def describe(self) -> dict[str, Any]:
        """Identity and settings for traces, defaults filled in (a key is never part of a config)."""
        filled = self.filled()
        return {f.name: getattr(filled, f.name) for f in fields(ModelConfig)}


#: Keys of a ``models`` section as documents before per-role endpoints wrote it.
_LEGACY_ROLES = {
    "model": "main",
    "imagination_model": "imagination",
    "grounding_model": "grounding",
    "skill_model": "skill",
}


def upgrade_models(models: Any) -> Any:
    """A ``models`` section in the current shape: older documents (``models.model``, ``models.imagination_model``,
    ``models.endpoint.base_url`` …) are rewritten to ``models.main.model``, ``models.imagination.model``,
    ``models.main.base_url`` …; an entry already in the new shape (a flag given over an old file) wins.

    Raises:
        ModelConfigError: When ``models.endpoint`` is no mapping.
    """
    if not isinstance(models, dict) or not (set(models) & {*_LEGACY_ROLES, "endpoint"}):
        return models
    out = {k: dict(v) if isinstance(v, dict) else v for k, v in models.items() if k not in _LEGACY_ROLES}
    for old, role in _LEGACY_ROLES.items():
        if models.get(old) is not None:
            entry = out.setdefault(role, {})
            if isinstance(entry, dict):
                entry.setdefault("model", models[old])
    endpoint = out.pop("endpoint", None)
    if endpoint is not None:
        if not isinstance(endpoint, dict):
            raise ModelConfigError(f"models.endpoint (now models.main): expected a mapping, got {endpoint!r}")
        main = out.setdefault("main", {})
        if isinstance(main, dict):
            for k, v in endpoint.items():
                if k == "max_tokens" and v is None:
                    v = 0  # the old "no limit"
                if v is not None:
                    main.setdefault(k, v)
    return out
