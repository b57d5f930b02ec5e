"""Talking to model endpoints and reading what models write.

The ground floor shared by every agent (main, Imagination, Skill Agent, evolution roles) and
by VLM grounding: the endpoint config, the OpenAI-compatible client with retries and usage,
the record of every call made (:mod:`waa.models.transcript`), tool-call and argument parsing,
coordinate profiles, and the prompts (package data). It imports nothing else of ``waa``.
"""

from waa.models.config import ModelConfig
from waa.models.errors import CoordinateError, EndpointError, ModelConfigError, ModelError, ToolCallParseError

__all__ = ["CoordinateError", "EndpointError", "ModelConfig", "ModelConfigError", "ModelError", "ToolCallParseError"]
