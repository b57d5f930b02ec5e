"""Exceptions of the world room."""


class WorldError(Exception):
    """Base class for errors raised by :mod:`waa.world`."""


class UnknownTaskError(WorldError, KeyError):
    """A task name that is not in the registry; the message lists the closest names."""

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return str(self.args[0]) if self.args else ""


class InitIndexError(WorldError, IndexError):
    """An init-state index outside the task's valid range."""


class SimulatorError(WorldError):
    """The simulator could not build, reset or step (the message gives the cause)."""
