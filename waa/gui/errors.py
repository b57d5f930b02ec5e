"""Errors of the Canvas-GUI."""


class GuiError(Exception):
    """A GUI request that cannot be carried out (the message says why and what to do)."""


class NotControllerError(GuiError):
    """A watching client tried to act; only the controlling client may."""
