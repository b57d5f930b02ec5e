"""Registries: the set of tools one agent may call, and the handler bound to each.

Three registries exist — ``main`` (the pilot), ``imagination`` and ``skill`` — each built from
a typed config. Handlers are bound by name afterwards by whoever implements them, so this
package stays independent of how the tools act on the workspace.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any, Protocol

from waa.tools.definition import ToolDefinition
from waa.tools.errors import ToolDefinitionError
from waa.tools.feedback import Feedback
from waa.tools.imagination_tools import imagination_definitions
from waa.tools.main_tools import main_definitions
from waa.tools.skill_tools import skill_definitions


class ToolHandler(Protocol):
    """Carries out one tool: receives the validated arguments dataclass, answers :class:`Feedback`.

    A handler refuses a call it cannot carry out by returning ``Feedback.refused(...)`` or raising
    :class:`~waa.tools.errors.ToolRefusal`; it never needs to re-check types or bounds.
    """

    def __call__(self, args: Any, /) -> Feedback: ...


@dataclass(frozen=True)
class MainToolsConfig:
    """Which main-agent tools exist and the bounds that depend on the setup.

    Attributes:
        finish_task: Offer ``finish_task`` (the paper can remove it by configuration).
        drag_coordinate_max: Largest drag coordinate of the active Canvas coordinate profile,
            or ``None`` to leave the bound to the drag handler.
    """

    finish_task: bool = True
    drag_coordinate_max: float | None = None

    def __post_init__(self) -> None:
        if self.drag_coordinate_max is not None and not self.drag_coordinate_max > 0:
            raise ValueError(f"drag_coordinate_max must be positive, got {self.drag_coordinate_max}")


@dataclass(frozen=True)
class SkillToolsConfig:
    """Bounds of the Skill Agent's functions.

    Attributes:
        max_reference_images: Largest number of reference images one evidence selection may request.
    """

    max_reference_images: int = 4

    def __post_init__(self) -> None:
        if self.max_reference_images < 0:
            raise ValueError(f"max_reference_images must be >= 0, got {self.max_reference_images}")


class ToolRegistry:
    """An ordered set of tool definitions with their bound handlers."""

    def __init__(self, name: str, definitions: list[ToolDefinition]) -> None:
        self.name = name
        self._defs: dict[str, ToolDefinition] = {}
        for d in definitions:
            if d.name in self._defs:
                raise ToolDefinitionError(f"{name} registry: duplicate tool {d.name!r}")
            self._defs[d.name] = d
        self._handlers: dict[str, ToolHandler] = {}

    def __contains__(self, name: object) -> bool:
        return name in self._defs

    def __iter__(self) -> Iterator[ToolDefinition]:
        return iter(self._defs.values())

    def __len__(self) -> int:
        return len(self._defs)

    def __getitem__(self, name: str) -> ToolDefinition:
        return self._defs[name]

    def names(self) -> list[str]:
        return list(self._defs)

    def openai_tools(self) -> list[dict[str, Any]]:
        """The ``tools`` list of a chat-completions request."""
        return [d.openai_schema() for d in self]

    def describe(self) -> list[dict[str, Any]]:
        """JSON-able description of every tool (GUI, trace header)."""
        return [d.describe() for d in self]

    def bind(self, name: str, handler: ToolHandler) -> None:
        """Bind (or rebind) the handler of a tool.

        Raises:
            ToolDefinitionError: If the registry has no such tool (a wiring mistake).
        """
        if name not in self._defs:
            raise ToolDefinitionError(f"{self.name} registry has no tool {name!r}; it has {self.names()}")
        if not callable(handler):
            raise ToolDefinitionError(f"handler for {name!r} is not callable")
        self._handlers[name] = handler

    def bind_all(self, handlers: Mapping[str, ToolHandler]) -> None:
        """Bind several handlers at once."""
        for name, handler in handlers.items():
            self.bind(name, handler)

    def handler(self, name: str) -> ToolHandler | None:
        return self._handlers.get(name)

    def unbound(self) -> list[str]:
        """Tools without a handler (the harness should bind them all before an episode)."""
        return [n for n in self._defs if n not in self._handlers]

    def unknown_tool_message(self, name: str) -> str:
        """Feedback for a call to a tool this registry does not have."""
        hint = difflib.get_close_matches(name, self.names(), n=1)
        extra = f" Did you mean {hint[0]}?" if hint else ""
        return f"There is no tool named {name!r}.{extra} Available tools: {', '.join(self.names())}."


def _no_agent(tool: str, agent: str, alternative: str) -> ToolHandler:
    def handler(args: Any, /) -> Feedback:
        return Feedback.refused(f"{tool}: no {agent} is configured in this run, so nothing was done. {alternative}")

    return handler


def main_registry(config: MainToolsConfig | None = None) -> ToolRegistry:
    """The pilot's registry. ``imagine_action`` and ``consult_mmskill`` come bound to handlers that
    answer that no Imagination / Skill agent is configured; rebind them when an agent exists."""
    config = config or MainToolsConfig()
    defs = main_definitions(config.drag_coordinate_max)
    if not config.finish_task:
        defs = [d for d in defs if d.name != "finish_task"]
    reg = ToolRegistry("main", defs)
    reg.bind(
        "imagine_action",
        _no_agent(
            "imagine_action",
            "Imagination Agent",
            "Inspect the preview in the Contact views yourself and adjust it with preview_pose.",
        ),
    )
    reg.bind(
        "consult_mmskill",
        _no_agent("consult_mmskill", "Skill Agent or skill library", "Continue from the task instruction."),
    )
    return reg


def imagination_registry() -> ToolRegistry:
    """The Imagination Agent's registry."""
    return ToolRegistry("imagination", imagination_definitions())


def skill_registry(config: SkillToolsConfig | None = None) -> ToolRegistry:
    """The Skill Agent's registry."""
    config = config or SkillToolsConfig()
    return ToolRegistry("skill", skill_definitions(config.max_reference_images))
