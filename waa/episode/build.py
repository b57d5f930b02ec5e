"""Live objects from the episode config: the pilot, the harness and its sub-agents.

The config is pure data; this is the one place that turns it into a pilot, a harness bound
to a world, the Imagination Agent, the grounding model and the skill library's consultation
(Skill Agent or inline) — each on its role's endpoint (``models.<role>``, the main one unless the
role names its own) — so ``waa run``, ``waa eval`` workers, branches and the GUI build episodes the
same way.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

from waa.agents.pilot import Pilot, make_pilot
from waa.config_codec import ConfigError
from waa.episode.config import EpisodeConfig
from waa.harness import Harness
from waa.traces.errors import TraceFormatError


@dataclass
class SubAgents:
    """Sub-agents of one episode's harness, closed with it."""

    agents: list[Any] = field(default_factory=list)

    def describe(self) -> dict[str, Any]:
        return {type(a).__name__: a.describe() for a in self.agents if hasattr(a, "describe")}

    def close(self) -> None:
        for a in self.agents:
            close = getattr(a, "close", None)
            if callable(close):
                close()


def build_pilot(config: EpisodeConfig) -> Pilot:
    """The pilot the config names, with its options (a model pilot gets its endpoint config).

    Raises:
        ConfigError: For options the pilot does not take.
    """
    options = dict(config.pilot.options)
    if config.pilot.type == "openai":
        options.setdefault("config", config.models.for_role("main"))
    try:
        return make_pilot(config.pilot.type, **options)
    except TypeError as e:
        raise ConfigError(f"pilot.options: {e}") from None


def build_harness(config: EpisodeConfig, world: Any) -> tuple[Harness, SubAgents]:
    """The harness for ``world`` with the sub-agents the config asks for."""
    grounding_config = None
    if config.harness.grounding == "vlm":
        from waa.perception.grounding.vlm import VLMGroundingConfig

        grounding_config = VLMGroundingConfig(model=config.models.for_role("grounding"), profile=config.harness.profile)
    harness = Harness(world, config.harness, grounding_config=grounding_config)
    subs = SubAgents()
    imagination = _imagination_model(config)
    if imagination is not None:
        from waa.agents.imagination import ImaginationAgent

        agent = ImaginationAgent(imagination)
        harness.enable_imagination(agent)
        subs.agents.append(agent)
    skills = build_skill_agent(config)
    if skills is not None:
        harness.enable_skills(skills)
        subs.agents.append(skills)
    return harness, subs


def pin_skills(config: EpisodeConfig) -> EpisodeConfig:
    """The document with its skill library validated and its name, version and hash filled in
    (every episode of an eval then runs, and is recorded, with exactly that library).

    Raises:
        ConfigError: As :func:`build_skill_agent`, before any episode starts.
    """
    s = config.skills
    if s.path is None:
        return config
    from waa.skills import SkillError, SkillLibrary, resolve

    try:
        info = SkillLibrary.load(resolve(s.path)).info
    except (SkillError, TraceFormatError) as e:  # a refused library file names itself: 'FILE: reason'
        raise ConfigError(f"skills.path {s.path!r}: {e}") from None
    for key, want, have in (("version", s.version, info.version), ("hash", s.hash, info.hash)):
        if want is not None and str(want) != have:
            raise ConfigError(f"skills.{key}: the document pins {want}, but {info.path} has {have}")
    if s.mode == "agent" and config.models.for_role("skill") is None:
        raise ConfigError(_NO_SKILL_MODEL)
    return replace(config, skills=replace(s, name=info.name, version=info.version, hash=info.hash))


_NO_SKILL_MODEL = (
    "--skills needs a model for the Skill Agent: pass --skill-model NAME or --model NAME (or --skill-mode inline)"
)


def build_skill_agent(config: EpisodeConfig):
    """What serves ``consult_mmskill`` over the library ``config.skills`` names: the Skill Agent
    (``mode: agent``) or :class:`~waa.agents.skill_inline.InlineSkills` (``mode: inline``, no model);
    ``None`` without a library.

    Raises:
        ConfigError: A broken library (every problem listed), one other than the pinned
            version / hash, or no model to serve the Skill Agent.
    """
    s = config.skills
    if s.path is None:
        return None
    from waa.agents.skill_agent import SkillAgent, SkillAgentConfig
    from waa.skills import SkillError, SkillLibrary, resolve

    try:
        library = SkillLibrary.load(resolve(s.path))
    except SkillError as e:
        raise ConfigError(f"skills.path {s.path!r}: {e}") from None
    info = library.info
    for key, want, have in (("version", s.version, info.version), ("hash", s.hash, info.hash)):
        if want is not None and str(want) != have:
            raise ConfigError(
                f"skills.{key}: the document pins {want}, but {info.path} has {have}; "
                f"drop skills.{key} or restore the library"
            )
    if s.mode == "inline":
        from waa.agents.skill_inline import InlineSkills

        return InlineSkills(library, s.max_reference_images)
    model = config.models.for_role("skill")
    if model is None:
        raise ConfigError(_NO_SKILL_MODEL)
    return SkillAgent(library, model, SkillAgentConfig(s.max_reference_images, s.max_turns))


def _imagination_model(config: EpisodeConfig):
    """The Imagination Agent's endpoint: a model named for it, or the main model when a model pilots."""
    m = config.models
    if m.imagination.model is not None or config.pilot.type == "openai":
        return m.for_role("imagination")
    return None
