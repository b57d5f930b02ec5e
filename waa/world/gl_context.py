"""Which thread holds a GL context: let go of it when done, and never free one another thread holds.

EGL lets a context be current in one thread at a time, and a thread that ends keeps the
context it had current. Renderers outlive the thread that drew with them (a grounding
renderer kept for the next episode, the GUI's episode thread followed by another), so a thread
that has finished an episode lets go of its context (:func:`release_current`), and a renderer
is freed only after its own context was made current in this thread (:func:`close_renderer`):
MuJoCo frees GL objects in whichever context is current, so freeing under another would
corrupt a live renderer's framebuffers.
"""

from __future__ import annotations

import os
from typing import Any


def release_current() -> None:
    """Leave no GL context current in this thread (no-op off EGL or before EGL was used)."""
    if os.environ.get("MUJOCO_GL") != "egl":
        return
    from mujoco import egl
    from OpenGL import EGL

    if egl.EGL_DISPLAY is not None:
        EGL.eglMakeCurrent(egl.EGL_DISPLAY, EGL.EGL_NO_SURFACE, EGL.EGL_NO_SURFACE, EGL.EGL_NO_CONTEXT)


def close_renderer(renderer: Any) -> None:
    """Free a ``mujoco.Renderer`` under its own context; one that another thread holds is left
    allocated (detached, so its finaliser frees nothing under the wrong context)."""
    gl = renderer._gl_context
    if gl is not None:
        try:
            gl.make_current()
        except Exception:  # EGL_BAD_ACCESS: current in another (possibly finished) thread
            renderer._mjr_context, renderer._gl_context = None, None
            return
    renderer.close()
