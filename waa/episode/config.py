"""The episode config document: one typed, validated description of an episode.

Everything that shapes an episode — task, init, pilot and its options, the harness
(backends, profile, budgets, workspace, motion), the model endpoints (no secrets) and the
skill library — lives in one nested dataclass tree. It is written whole into every
``episode.json``, round-trips through JSON/YAML (:mod:`waa.config_codec`), and the
``waa run`` / ``waa eval`` flags are generated from its fields (:mod:`waa.config_flags`).
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field, fields, make_dataclass, replace
from typing import Any

from waa.config_codec import ConfigError, from_dict, to_dict
from waa.config_flags import FloatArg, IntArg, PathArg, env_var_arg, flag, url_arg
from waa.episode.steps import RecordStepsConfig
from waa.harness.config import HarnessConfig
from waa.models.config import IMAGE_FORMATS, ModelConfig, upgrade_models
from waa.skills.library import BUILTIN

#: ``--imagination-model none`` turns the Imagination Agent off.
OFF = "none"

#: How a consulted skill reaches the main agent: through the Skill Agent, or inline in its own context.
SKILL_MODES = ("agent", "inline")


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


#: Every model role, as the document names it (``models.<role>``) and as flags spell it (``--<role>-model``).
ROLES = ("main", "imagination", "grounding", "skill", "learner", "editor", "reviewer")


@dataclass(frozen=True)
class MainEndpoint(ModelConfig):
    """The main agent's endpoint (``models.main``), also what every other role falls back to.

    A :class:`~waa.models.config.ModelConfig` whose fields carry the shared flags (``--model``,
    ``--base-url``, ``--timeout`` …); the fields it leaves ``None`` take the defaults of
    :data:`waa.models.config.DEFAULTS`.
    """

    model: str | None = field(default=None, metadata=flag("--model", "main agent's model (else $WAA_MODEL)"))
    base_url: str | None = field(
        default=None,
        metadata=flag("--base-url", "main agent's endpoint URL (else $WAA_BASE_URL; OpenAI)", type=url_arg()),
    )
    api_key_env: str | None = field(
        default=None, metadata=flag("--api-key-env", "variable holding the main agent's API key", type=env_var_arg())
    )
    timeout_s: float | None = field(
        default=None, metadata=flag("--timeout", "per-call timeout, s (default 120)", type=FloatArg(0, lo_open=True))
    )
    max_retries: int | None = field(
        default=None, metadata=flag("--max-retries", "retries on 429/5xx/timeouts (default 4)", type=IntArg(0))
    )
    temperature: float | None = field(
        default=None, metadata=flag("--temperature", "sampling temperature", type=FloatArg(0, 2))
    )
    max_tokens: int | None = field(
        default=None,
        metadata=flag("--max-tokens", "most output tokens per reply (default 4096; 0: no limit)", type=IntArg(0)),
    )
    image_format: str | None = field(
        default=None, metadata=flag("--image-format", "Canvas encoding (default png)", choices=IMAGE_FORMATS)
    )
    image_max_side: int | None = field(
        default=None, metadata=flag("--image-max-side", "downscale the Canvas (px, >= 64)", type=IntArg(64))
    )
    price_in: float | None = field(
        default=None, metadata=flag("--price-in", "USD per million input tokens", type=FloatArg(0))
    )
    price_out: float | None = field(
        default=None, metadata=flag("--price-out", "USD per million output tokens", type=FloatArg(0))
    )


def _role_endpoint(role: str, who: str, model_help: str = "") -> type[ModelConfig]:
    """The endpoint type of ``models.<role>``: a :class:`ModelConfig` whose identity fields carry the role's
    flags ``--<role>-model``, ``--<role>-base-url`` and ``--<role>-api-key-env`` (flags are read off the
    field metadata of the nested type, so each role needs its own subclass; the fields are the same)."""
    p = f"--{role}-"
    cls = make_dataclass(
        f"{role.capitalize()}Endpoint",
        [
            (
                "model",
                str | None,
                field(default=None, metadata=flag(p + "model", model_help or f"model of {who} (default: --model)")),
            ),
            (
                "base_url",
                str | None,
                field(
                    default=None,
                    metadata=flag(p + "base-url", f"endpoint URL of {who} (default: --base-url)", type=url_arg()),
                ),
            ),
            (
                "api_key_env",
                str | None,
                field(
                    default=None,
                    metadata=flag(
                        p + "api-key-env",
                        f"variable holding the key of {who} (default: --api-key-env when at main's URL)",
                        type=env_var_arg(),
                    ),
                ),
            ),
        ],
        bases=(ModelConfig,),
        frozen=True,
    )
    cls.__module__ = __name__
    cls.__doc__ = (
        f"The endpoint of {who} (``models.{role}``): a ModelConfig whose ``None`` fields are the main endpoint's "
        "(see :meth:`ModelConfig.over`)."
    )
    return cls


ImaginationEndpoint = _role_endpoint(
    "imagination", "the Imagination Agent", "model of the Imagination Agent (default: --model; none = off)"
)
GroundingEndpoint = _role_endpoint("grounding", "the grounding VLM (--grounding vlm)")
SkillEndpoint = _role_endpoint("skill", "the Skill Agent")


@dataclass(frozen=True)
class ModelsConfig:
    """The endpoint of every model role (no secrets: a key is named by its variable).

    Each role is one :class:`~waa.models.config.ModelConfig`. What a role leaves ``None`` is the
    main endpoint's (:meth:`ModelConfig.over`), so a role without an endpoint of its own talks to
    the main one; ``model: none`` turns a role off (the Imagination Agent, say). The paper's student
    evaluation replaces the main agent only: ``--base-url STUDENT --model S --imagination-base-url
    TEACHER --imagination-model T --skill-base-url TEACHER ...``.

    Attributes:
        main: The main agent (``waa run --pilot openai``); the fallback of every other role.
        imagination: The Imagination Agent (on by default when a model pilots).
        grounding: ``--grounding vlm``.
        skill: The Skill Agent (both stages).
        learner: The skill Learner (``waa skills learn``, which reads these three from ``--config FILE``
            and its own flags ``--learner-model``, ``--editor-base-url`` …).
        editor: The skill Editor.
        reviewer: The skill Reviewer.
    """

    main: MainEndpoint = field(default_factory=MainEndpoint)
    imagination: ImaginationEndpoint = field(default_factory=ImaginationEndpoint)
    grounding: GroundingEndpoint = field(default_factory=GroundingEndpoint)
    skill: SkillEndpoint = field(default_factory=SkillEndpoint)
    # the evolution roles run in `waa skills learn`, which declares their flags itself (none on `waa run`)
    learner: ModelConfig = field(default_factory=ModelConfig)
    editor: ModelConfig = field(default_factory=ModelConfig)
    reviewer: ModelConfig = field(default_factory=ModelConfig)

    def with_env(self) -> ModelsConfig:
        """Fill main's ``model`` / ``base_url`` from ``$WAA_MODEL`` / ``$WAA_BASE_URL`` so the document is explicit."""
        m = self.main
        model = m.model or os.environ.get("WAA_MODEL") or None
        base_url = m.base_url or os.environ.get("WAA_BASE_URL") or None
        return replace(self, main=replace(m, model=model, base_url=base_url))

    def endpoint(self, role: str) -> ModelConfig:
        """The document's entry of ``role`` as written (``None`` fields not yet taken from main).

        Raises:
            ConfigError: For a role that does not exist.
        """
        if role not in ROLES:
            raise ConfigError(f"no model role {role!r}; roles are: {', '.join(ROLES)}")
        return getattr(self, role)

    def name_for(self, role: str) -> str | None:
        """The model name serving ``role`` (one of :data:`ROLES`), or ``None`` (none named, or ``none``)."""
        name = self.endpoint(role).model or self.main.model
        return None if name == OFF else name

    def for_role(self, role: str) -> ModelConfig | None:
        """The resolved endpoint of ``role`` (``None`` when no model serves it): its own settings over main's,
        the rest defaults."""
        name = self.name_for(role)
        if not name:
            return None
        own = self.endpoint(role)
        merged = own if role == "main" else replace(own, model=name).over(self.main)
        return ModelConfig(**{f.name: getattr(merged, f.name) for f in fields(ModelConfig)}).resolved()


@dataclass(frozen=True)
class SkillsConfig:
    """The skill library consulted through ``consult_mmskill``.

    Attributes:
        path: Library folder, ``seed`` for the shipped seed skills, or ``None`` / ``none`` for no skills.
        name: The library's name (filled in from its manifest when the episode starts).
        version: The library's version; when given, a library with another version is refused.
        hash: The library's content hash; when given, a library with other content is refused.
        mode: ``agent``: ``consult_mmskill`` runs the Skill Agent (evidence selection, then scene-specific
            guidance; the reference images stay in its context). ``inline``: no Skill Agent; the main agent
            receives the skill's text and its reference images itself.
        max_reference_images: Most reference images one consultation may bring: what one Skill Agent evidence
            selection may ask for, or how many the main agent is shown inline.
        max_turns: Replies per Skill Agent stage (first + corrections) before a consultation fails.
    """

    path: str | None = field(
        default=None,
        metadata=flag(
            "--skills",
            "skill library: PATH | seed | expert | none",
            type=PathArg("dir", specials=(*BUILTIN, "none"), versioned=True),
        ),
    )
    name: str | None = None
    version: str | None = None
    hash: str | None = None
    mode: str = field(
        default="agent",
        metadata=flag(
            "--skill-mode",
            "agent: a Skill Agent interprets the skill; inline: the main agent reads it",
            choices=SKILL_MODES,
        ),
    )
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
        if self.mode not in SKILL_MODES:
            raise ConfigError(f"skills.mode must be one of {', '.join(SKILL_MODES)}, got {self.mode!r}")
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
    out: str | None = field(
        default=None,
        metadata=flag("--out", "episode folder (default runs/<task>/init_<N>)", type=PathArg("dir", output=True)),
    )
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
            raise ConfigError("--grounding vlm needs a model: pass --grounding-model NAME or --model NAME")

    def to_dict(self) -> dict[str, Any]:
        return to_dict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> EpisodeConfig:
        """The document ``data`` (an older ``models`` section is read too, see
        :func:`waa.models.config.upgrade_models`)."""
        if isinstance(data, dict) and "models" in data:
            try:
                data = {**data, "models": upgrade_models(data["models"])}
            except ValueError as e:
                raise ConfigError(str(e)) from None
        return from_dict(cls, data)
