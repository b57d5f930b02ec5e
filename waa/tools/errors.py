"""Exceptions of the tools room (a malformed call is :class:`waa.models.errors.ToolCallParseError`)."""

from waa.models.errors import ToolCallParseError  # noqa: F401  (part of the tools surface)


class ToolError(Exception):
    """Base class for errors raised by :mod:`waa.tools`."""


class ToolDefinitionError(ToolError):
    """A tool definition or registry is malformed (a programming error, raised loudly)."""


class ToolArgumentError(ToolError):
    """A call's arguments do not match the tool's definition.

    Attributes:
        tool: The tool that was called.
        problems: One actionable sentence per problem (argument, given value, what is allowed).
        signature: The tool's signature, appended to the message so the pilot can retry.
    """

    def __init__(self, tool: str, problems: list[str], signature: str = "") -> None:
        self.tool = tool
        self.problems = list(problems)
        self.signature = signature
        text = f"{tool}: " + "; ".join(self.problems) + "."
        if signature:
            text += f" Expected {signature}."
        super().__init__(text)


class ToolRefusal(ToolError):
    """Raised by a handler to refuse a call cleanly; the message goes to the pilot as feedback."""
