"""Exceptions of the models room (talking to model endpoints, reading what models write)."""


class ModelError(Exception):
    """Base class for errors raised by :mod:`waa.models`."""


class ModelConfigError(ModelError, ValueError):
    """A model setting is missing or invalid (the message names the flag / variable to set)."""


class EndpointError(ModelError):
    """The model endpoint refused the request or stayed unavailable (the episode ends with this reason)."""


class ToolCallParseError(ModelError, ValueError):
    """A model's tool call is not a JSON object of arguments (it is never executed as code)."""


class CoordinateError(ModelError, ValueError):
    """Canvas coordinates that are malformed or fall outside every panel."""


class PromptError(ModelError, KeyError):
    """A prompt that does not exist, or a placeholder without a value."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""
