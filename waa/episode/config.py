"""The episode config document: one typed, validated description of an episode.

Everything that shapes an episode — task, init, pilot and its options, the harness
(backends, profile, budgets, workspace, motion), the model endpoints (no secrets) and the
skill library — lives in one nested dataclass tree. It is written whole into every
``episode.json``, round-trips through JSON/YAML (:mod:`waa.config_codec`), and the
``waa run`` / ``waa eval`` flags are generated from its fields (:mod:`waa.config_flags`).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field, replace
from typing import Any

from waa.config_codec import ConfigError, from_dict, to_dict
from waa.config_flags import flag
from waa.episode.steps import RecordStepsConfig
from waa.harness.config import HarnessConfig
from waa.models.config import IMAGE_FORMATS, ModelConfig

#: ``--imagination-model none`` turns the Imagination Agent off.
OFF = "none"


@dataclass(frozen=True)
class PilotConfig:
    """Who picks each tool call.

    Attributes:
        type: Pilot registry name (``scripted``, ``openai``, ``human``, or a registered third-party pilot).
        options: Keyword arguments of that pilot (JSON values; never secrets — keys come from the environment).
    """

    type: str = field(default="scripted", metadata=flag("--pilot", "who pilots: scripted | openai | human"))
    options: dict[str, Any] = field(
        default_factory=dict,
        metadata=flag("--pilot-option", "pilot keyword argument KEY=VALUE (JSON value), repeatable", action="append"),
    )

    def __post_init__(self) -> None:
        from waa.agents.pilot import PILOTS

        if self.type not in PILOTS.names():
            raise ConfigError(f"unknown pilot {self.type!r}; pilots are: {', '.join(PILOTS.names())}")
        secret = [k for k in self.options if any(w in k.lower() for w in ("key", "token", "secret", "password"))]
        if secret:
            raise ConfigError(
                f"pilot option(s) {', '.join(secret)} look like secrets; pass them through the environment"
            )


@dataclass(frozen=True)
class EndpointConfig:
    """Settings shared by every model endpoint of the episode (main, Imagination, grounding, skills).

    Attributes:
        base_url: OpenAI-compatible endpoint ending in ``/v1`` (``None``: ``$WAA_BASE_URL``, else OpenAI).
        api_key_env: Variable holding the API key (default: ``WAA_API_KEY``, then ``GEMINI_``/``OPENAI_API_KEY``).
        timeout_s: Per-call timeout, seconds.
        max_retries: Retries on 429 / 5xx / timeouts / unusable answers.
        backoff_s: First retry delay (doubled per retry) when the server names none.
        image_format: Canvas encoding sent to models.
        image_max_side: Downscale the Canvas to this longer side (px); ``None`` keeps it.
        temperature: Sampling temperature (``None``: the endpoint's default).
        max_tokens: Most output tokens per reply.
        price_in: USD per million input tokens (cost accounting).
        price_out: USD per million output tokens.
    """

    base_url: str | None = field(default=None, metadata=flag("--base-url", "endpoint URL (else $WAA_BASE_URL)"))
    api_key_env: str | None = field(default=None, metadata=flag("--api-key-env", "variable holding the API key"))
    timeout_s: float = field(default=120.0, metadata=flag("--timeout", "per-call timeout, s"))
    max_retries: int = field(default=4, metadata=flag("--max-retries", "retries on 429/5xx/timeouts"))
    backoff_s: float = 1.0
    image_format: str = field(default="png", metadata=flag("--image-format", "Canvas encoding", choices=IMAGE_FORMATS))
    image_max_side: int | None = field(default=None, metadata=flag("--image-max-side", "downscale the Canvas (px)"))
    temperature: float | None = field(default=None, metadata=flag("--temperature", "sampling temperature"))
    max_tokens: int | None = 4096
    price_in: float | None = field(default=None, metadata=flag("--price-in", "USD per million input tokens"))
    price_out: float | None = field(default=None, metadata=flag("--price-out", "USD per million output tokens"))


@dataclass(frozen=True)
class ModelsConfig:
    """Which model serves each role. A role's ``None`` falls back to ``model``; ``"none"`` turns it off.

    Attributes:
        model: The main agent's model (also the default of every other role).
        imagination_model: Imagination Agent (default: the main model when a model pilots).
        grounding_model: ``--grounding vlm`` (default: the main model).
        skill_model: Skill Agent (default: the main model).
        endpoint: Shared endpoint settings.
    """

    model: str | None = field(default=None, metadata=flag("--model", "model name (else $WAA_MODEL)"))
    imagination_model: str | None = field(
        default=None, metadata=flag("--imagination-model", "Imagination Agent's model (default: --model; none = off)")
    )
    grounding_model: str | None = field(default=None, metadata=flag("--grounding-model", "model of --grounding vlm"))
    skill_model: str | None = field(default=None, metadata=flag("--skill-model", "Skill Agent's model"))
    endpoint: EndpointConfig = field(default_factory=EndpointConfig)

    def with_env(self) -> ModelsConfig:
        """Fill ``model`` / ``base_url`` from ``$WAA_MODEL`` / ``$WAA_BASE_URL`` so the document is explicit."""
        ep = self.endpoint
        if ep.base_url is None and os.environ.get("WAA_BASE_URL"):
            ep = replace(ep, base_url=os.environ["WAA_BASE_URL"])
        return replace(self, model=self.model or os.environ.get("WAA_MODEL") or None, endpoint=ep)

    def name_for(self, role: str) -> str | None:
        """The model name serving ``role`` (``main``, ``imagination``, ``grounding``, ``skill``), or ``None``."""
        own = {"main": self.model, "imagination": self.imagination_model, "grounding": self.grounding_model}
        name = own.get(role, getattr(self, f"{role}_model", None))
        if name == OFF:
            return None
        return name or self.model

    def for_role(self, role: str) -> ModelConfig | None:
        """The endpoint config of ``role`` (``None`` when no model serves it)."""
        name = self.name_for(role)
        if not name:
            return None
        ep = self.endpoint
        return ModelConfig(
            model=name,
            base_url=ep.base_url,
            api_key_env=ep.api_key_env,
            timeout_s=ep.timeout_s,
            max_retries=ep.max_retries,
            backoff_s=ep.backoff_s,
            image_format=ep.image_format,
            image_max_side=ep.image_max_side,
            temperature=ep.temperature,
            max_tokens=ep.max_tokens,
            price_input_per_mtok=ep.price_in,
            price_output_per_mtok=ep.price_out,
        )


@dataclass(frozen=True)
class SkillsConfig:
    """The skill library consulted through ``consult_mmskill``.

    Attributes:
        path: Library folder, ``seed`` for the shipped seed skills, or ``None`` / ``none`` for no skills.
        name: The library's name (filled in from its manifest when the episode starts).
        version: The library's version; when given, a library with another version is refused.
        hash: The library's content hash; when given, a library with other content is refused.
        max_reference_images: Most reference images one Skill Agent evidence selection may ask for.
        max_turns: Replies per Skill Agent stage (first + corrections) before a consultation fails.
    """

    path: str | None = field(default=None, metadata=flag("--skills", "skill library: PATH | seed | none"))
    name: str | None = None
    version: str | None = None
    hash: str | None = None
    max_reference_images: int = field(default=4, metadata=flag("--skill-max-images", "reference images per consult"))
    max_turns: int = field(default=2, metadata=flag("--skill-max-turns", "Skill Agent replies per stage"))

    def __post_init__(self) -> None:
        if self.path is not None and (not isinstance(self.path, str) or not self.path.strip()):
            raise ConfigError(f"skills.path: a folder, seed or none, got {self.path!r}")
        if self.path is not None and self.path.strip().lower() == OFF:
            object.__setattr__(self, "path", None)
        if self.path is None and (self.version or self.hash):
            raise ConfigError("skills.version / skills.hash pin a library, but skills.path is none")
        if self.hash is not None and not str(self.hash).startswith("sha256:"):
            raise ConfigError(f"skills.hash must look like sha256:<hex>, got {self.hash!r}")
        if self.max_reference_images < 0:
            raise ConfigError(f"skills.max_reference_images must be >= 0, got {self.max_reference_images}")
        if self.max_turns < 1:
            raise ConfigError(f"skills.max_turns must be >= 1, got {self.max_turns}")


@dataclass(frozen=True)
class EpisodeConfig:
    """One episode, completely.

    Attributes:
        task: Registry task name (``waa tasks``), e.g. ``libero_pro/spatial_swap/3``.
        init: Init-state index.
        out: Episode folder (default ``runs/<task>/init_<N>``).
        pilot: Who pilots.
        harness: Backends, profile, budgets, workspace and motion.
        models: Model endpoints per role (no secrets).
        skills: Skill library.
        record_steps: Control-rate recording into ``steps/`` (``--record-steps HZ``; off by default).
    """

    task: str = field(default="", metadata=flag("task", "registry name, e.g. robosuite/lift", True, nargs="?"))
    init: int = field(default=0, metadata=flag("--init", "init-state index"))
    out: str | None = field(default=None, metadata=flag("--out", "episode folder (default runs/<task>/init_<N>)"))
    pilot: PilotConfig = field(default_factory=PilotConfig)
    harness: HarnessConfig = field(default_factory=HarnessConfig)
    models: ModelsConfig = field(default_factory=ModelsConfig)
    skills: SkillsConfig = field(default_factory=SkillsConfig)
    record_steps: RecordStepsConfig = field(default_factory=RecordStepsConfig)

    def __post_init__(self) -> None:
        if self.init < 0:
            raise ConfigError(f"init: must be >= 0, got {self.init}")

    @property
    def folder(self) -> str:
        return self.out or f"runs/{self.task.replace('/', '_')}/init_{self.init}"

    def check_runnable(self) -> None:
        """Refuse a document that cannot run (no task, a model role without a model).

        Raises:
            ConfigError: With the flag to set.
        """
        if not self.task:
            raise ConfigError("no task: name one (e.g. robosuite/lift), or pass --config FILE / --branch RUN_DIR")
        if self.pilot.type == "openai" and not self.models.name_for("main"):
            raise ConfigError("--pilot openai needs a model: pass --model NAME or set WAA_MODEL")
        if self.harness.grounding == "vlm" and not self.models.name_for("grounding"):
            raise ConfigError("--grounding vlm needs a model: pass --grounding-model or --model NAME")

    def to_dict(self) -> dict[str, Any]:
        return to_dict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> EpisodeConfig:
        return from_dict(cls, data)
