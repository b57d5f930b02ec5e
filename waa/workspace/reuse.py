"""What a Canvas can reuse from the previous one built on the same capture.

A query or proposal turn does not move the world, so the source hands back the same
:class:`~waa.perception.sources.base.Capture` object and everything computed from it (camera
images, the interaction region for the same target, the Contact views, their splats and
shading, the ghost's samples and splats) is the same as last time; only the overlays are
drawn anew. Entries are keyed by every input besides the capture; a new capture drops
them all.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np

from waa.world.camera import Camera

T = TypeVar("T")


def array_key(a: Any) -> tuple | None:
    """A hashable, exact key of an array-like (``None`` stays ``None``)."""
    if a is None:
        return None
    arr = np.ascontiguousarray(a)
    return arr.dtype.str, arr.shape, arr.tobytes()


def camera_key(cam: Camera) -> tuple:
    """A hashable, exact key of a camera's image size, intrinsics and pose."""
    return cam.width, cam.height, cam.K.tobytes(), cam.T_base_cam.tobytes()


class CaptureMemo:
    """Results computed from one capture, by kind and key (see the module docstring)."""

    def __init__(self) -> None:
        self._capture: object | None = None
        self._entries: dict[tuple, Any] = {}
        self.hits: list[str] = []

    def begin(self, capture: object) -> None:
        """Start a turn on ``capture``: everything is dropped unless it is the previous one."""
        if capture is not self._capture:
            self._capture = capture
            self._entries.clear()
        self.hits = []

    def get(self, kind: str, key: tuple, compute: Callable[[], T], count: bool = True) -> T:
        """The entry ``(kind, key)``, computed (and kept) on the first request; ``hits`` lists
        the kinds found (``count=False``: a helper shared within one turn, not listed)."""
        k = (kind, key)
        if k in self._entries:
            if count:
                self.hits.append(kind)
            return self._entries[k]
        value = compute()
        self._entries[k] = value
        return value

    def has(self, kind: str, key: tuple) -> bool:
        """Whether ``(kind, key)`` is kept (a :meth:`get` would not compute it)."""
        return (kind, key) in self._entries

    def clear(self) -> None:
        self._capture = None
        self._entries.clear()
