"""Errors of the Canvas-GUI."""


class GuiError(Exception):
    """A GUI request that cannot be carried out (the message says why and what to do)."""


class NotControllerError(GuiError):
    """A watching client tried to act; only the controlling client may."""


class RecordedError(GuiError):
    """A recorded episode (or a file in it) the page asked for that cannot be served.

    Attributes:
        status: The HTTP status it is answered with: 400 for a path the page may not name (absolute,
            ``..``, a link out of the runs folder), 404 for one that does not exist, 422 for recorded
            data that is refused on reading (corrupt, oversized, a path inside it that leads out).
    """

    def __init__(self, status: int, reason: str) -> None:
        # one line: the page shows it as it is, and a log line stays a line
        super().__init__(" ".join(str(reason).split()))
        self.status = status
