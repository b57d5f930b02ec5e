"""Exceptions of the perception room."""


class PerceptionError(Exception):
    """Base class for errors raised by :mod:`waa.perception`."""


class UnknownSourceError(PerceptionError, KeyError):
    """A point-cloud source name that is not registered; the message lists the valid ones."""

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return str(self.args[0]) if self.args else ""


class CaptureError(PerceptionError):
    """A source could not produce a point cloud (the message says why)."""
