"""Exceptions of the export room."""

from waa.traces.errors import TraceError


class ExportError(TraceError):
    """An export that cannot be made (nothing to export, an output folder in the way, a missing extra)."""
