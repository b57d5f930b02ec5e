"""One tool: its class, description and arguments, and everything derived from them."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

from waa.tools.errors import ToolArgumentError, ToolDefinitionError
from waa.tools.fields import ArgSpec, arg_specs
from waa.tools.schema import parameters_schema
from waa.tools.validation import check_arguments, signature


class ToolClass(StrEnum):
    """What a tool may change.

    ``query`` reads the workspace (perception, skills) and never changes the world;
    ``proposal`` creates or edits virtual actions (previews) and never moves the robot;
    ``execution`` acts for real: it moves the robot, or ends the episode or sub-agent session.
    """

    QUERY = "query"
    PROPOSAL = "proposal"
    EXECUTION = "execution"


@dataclass(frozen=True)
class ToolDefinition:
    """A function a pilot can call.

    Attributes:
        name: Function name (the paper's).
        tool_class: See :class:`ToolClass`.
        description: What it does and answers, in words a model acts on.
        args_type: Frozen dataclass of its arguments (fields declared with :func:`~waa.tools.fields.arg`).
            It may define ``check(self) -> list[str]`` for rules spanning several arguments.
        example: A valid arguments object (documentation, GUI defaults, tests).
        moves_robot: Whether a successful call moves the physical robot.
        terminal: Whether a successful call ends the episode or the sub-agent session.
        arg_overrides: Per-argument metadata replacing the dataclass's (bounds from configuration).
    """

    name: str
    tool_class: ToolClass
    description: str
    args_type: type
    example: Mapping[str, Any]
    moves_robot: bool = False
    terminal: bool = False
    arg_overrides: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    specs: tuple[ArgSpec, ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if not self.name.isidentifier():
            raise ToolDefinitionError(f"tool name {self.name!r} is not an identifier")
        if not self.description.strip():
            raise ToolDefinitionError(f"{self.name}: empty description")
        if self.moves_robot and self.tool_class is not ToolClass.EXECUTION:
            raise ToolDefinitionError(f"{self.name}: only execution tools may move the robot")
        overrides = {k: dict(v) for k, v in self.arg_overrides.items()}
        object.__setattr__(self, "specs", arg_specs(self.args_type, overrides))

    @property
    def signature(self) -> str:
        """``name(arg: type, opt?: type)``."""
        return signature(self.name, self.specs)

    def parameters(self) -> dict[str, Any]:
        """JSON schema of the arguments object."""
        return parameters_schema(self.specs)

    def openai_schema(self) -> dict[str, Any]:
        """The entry of an OpenAI ``tools`` list."""
        return {
            "type": "function",
            "function": {"name": self.name, "description": self.description, "parameters": self.parameters()},
        }

    def validate(self, raw: Mapping[str, Any]) -> Any:
        """Check decoded JSON arguments and build the arguments dataclass.

        Raises:
            ToolArgumentError: With one sentence per problem and the tool's signature.
        """
        if not isinstance(raw, Mapping):
            raise ToolArgumentError(self.name, ["arguments must be a JSON object"], self.signature)
        problems, values = check_arguments(self.specs, raw)
        if problems:
            raise ToolArgumentError(self.name, problems, self.signature)
        args = self.args_type(**values)
        cross = getattr(args, "check", None)
        problems = list(cross()) if callable(cross) else []
        if problems:
            raise ToolArgumentError(self.name, problems, self.signature)
        return args

    def record(self, args: Any) -> dict[str, Any]:
        """Stable JSON form of validated arguments: declaration order, omitted optionals left out."""
        out = {}
        for spec in self.specs:
            v = getattr(args, spec.name)
            if v is not None:
                out[spec.name] = list(v) if isinstance(v, tuple) else v
        return out

    def ref_args(self, args: Any) -> list[tuple[str, str, str]]:
        """``(argument, reference id, kind)`` of every present reference argument."""
        out = []
        for spec in self.specs:
            v = getattr(args, spec.name)
            if spec.ref_kind and v is not None:
                out.append((spec.name, v, spec.ref_kind))
        return out

    def describe(self) -> dict[str, Any]:
        """JSON-able description (GUI buttons, trace headers)."""
        return {
            "name": self.name,
            "class": self.tool_class.value,
            "description": self.description,
            "signature": self.signature,
            "moves_robot": self.moves_robot,
            "terminal": self.terminal,
            "parameters": self.parameters(),
            "example": dict(self.example),
        }
