"""Exceptions of the workspace room.

Drag errors carry a stable ``reason`` code (for tool feedback and traces) and a
message that tells the pilot what to do instead.
"""

from waa.models.errors import CoordinateError  # noqa: F401  (the Canvas raises it too)


class WorkspaceError(Exception):
    """Base class for errors raised by :mod:`waa.workspace`."""


class ViewSelectionError(WorkspaceError):
    """No pair of Contact views could be chosen (e.g. an empty interaction region)."""


class DragError(WorkspaceError, ValueError):
    """A drag that cannot be turned into a gripper motion."""

    reason = "invalid_drag"


class DragOutOfCanvasError(DragError):
    """An endpoint lies outside every panel of the Canvas."""

    reason = "out_of_canvas"


class DragNotInContactViewError(DragError):
    """An endpoint lies in a panel that is not a Contact view."""

    reason = "not_in_contact_view"


class DragCrossPanelError(DragError):
    """Start and end lie in different panels."""

    reason = "cross_panel"


class DragEmptyStartError(DragError):
    """The start pixel shows empty space (no depth)."""

    reason = "empty_start"


class DragOccludedStartError(DragError):
    """The start pixel shows the scene in front of the gripper or held object."""

    reason = "occluded_start"


class DragStationaryStartError(DragError):
    """The start pixel lies on a stationary object, which a gripper motion cannot move."""

    reason = "stationary_start"


class DragDegenerateError(DragError):
    """The view is too grazing for the requested axis (the ray is nearly parallel to it)."""

    reason = "degenerate_view"
