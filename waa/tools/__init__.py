"""The function-calling surface: one typed definition per tool, registries, validation, dispatch.

Typical use by the harness::

    reg = main_registry(MainToolsConfig(finish_task=True))
    reg.bind("execute_action", my_execute)          # (ExecuteArgs) -> Feedback
    tools = reg.openai_tools()                       # sent to the model
    call, fb = run_tool(reg, name, arguments_json, references)
"""

from waa.models.arguments import parse_arguments, parse_tool_call
from waa.tools.definition import ToolClass, ToolDefinition
from waa.tools.dispatch import ReferenceChecker, ToolCall, dispatch, run_tool
from waa.tools.errors import (
    ToolArgumentError,
    ToolCallParseError,
    ToolDefinitionError,
    ToolError,
    ToolRefusal,
)
from waa.tools.feedback import Feedback
from waa.tools.fields import ArgSpec, arg, arg_specs
from waa.tools.registry import (
    MainToolsConfig,
    SkillToolsConfig,
    ToolHandler,
    ToolRegistry,
    imagination_registry,
    main_registry,
    skill_registry,
)

__all__ = [
    "ArgSpec",
    "Feedback",
    "MainToolsConfig",
    "ReferenceChecker",
    "SkillToolsConfig",
    "ToolArgumentError",
    "ToolCall",
    "ToolCallParseError",
    "ToolClass",
    "ToolDefinition",
    "ToolDefinitionError",
    "ToolError",
    "ToolHandler",
    "ToolRefusal",
    "ToolRegistry",
    "arg",
    "arg_specs",
    "dispatch",
    "imagination_registry",
    "main_registry",
    "parse_arguments",
    "parse_tool_call",
    "run_tool",
    "skill_registry",
]
