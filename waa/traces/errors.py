"""Exceptions of the traces room."""


class TraceError(Exception):
    """Base class for errors raised by :mod:`waa.traces`."""


class TraceFormatError(TraceError):
    """A trace folder or file is missing or unreadable (the message names the file and the cause)."""


class TraceWriteError(TraceError):
    """The writer was used wrongly (folder already holds an episode, episode already finished)."""


class RecordedDataError(TraceFormatError):
    """Recorded data (a trace, skill library, dataset, demonstration) refused on reading.

    The message reads ``FILE: reason``: a path that leaves its folder, a file over its size limit, an
    executable or corrupt format, a value that is not finite.
    """
