"""A second GL context in a thread of its own, so that two cameras are drawn at once.

On a CPU renderer (Mesa's llvmpipe) a frame of a scene with many triangles is mostly
vertex work, which llvmpipe does in the thread that draws; MuJoCo's render calls let go
of Python's GIL, so a second thread with its own context draws other cameras meanwhile.
EGL lets a context be current in one thread only, so this one is made, used and freed
in its worker thread alone, and kept apart from the contexts the other renderers share.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from typing import TypeVar

import mujoco
import numpy as np
from numpy.typing import NDArray

from waa.perception.sources.fast_render import FastRGBDRenderer
from waa.world.gl_context import release_current

T = TypeVar("T")


class RenderThread:
    """A worker thread owning a :class:`FastRGBDRenderer` of one model, with its own GL context.

    Args:
        model: Scene model.
        T_world_base: Robot base pose in MuJoCo's world frame.
        size: Edge (px) of the largest square image it will draw. Its context is made now,
            while the caller waits, so that no other renderer is made meanwhile (making one
            changes the model's offscreen settings for a moment).
    """

    def __init__(self, model: mujoco.MjModel, T_world_base: NDArray[np.float64], size: int) -> None:
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="waa-render")
        self._renderer = FastRGBDRenderer(model, T_world_base, private=True)  # no GL until it draws
        try:
            self._pool.submit(self._renderer.prepare_context, size, size).result()
        except BaseException:  # no context (e.g. EGL refused a second one): leave no thread behind
            self.close()
            raise

    def submit(self, job: Callable[[FastRGBDRenderer], T]) -> Future[T]:
        """Run ``job(renderer)`` in the worker thread; its result or exception comes with the future."""
        return self._pool.submit(job, self._renderer)

    def close(self) -> None:
        """Free the context in its own thread and end the thread."""
        self._pool.submit(self._close).result()
        self._pool.shutdown(wait=True)

    def _close(self) -> None:
        self._renderer.close()
        release_current()
