"""Exceptions of the motion room.

Planning *outcomes* (unreachable, in collision, no path) are never raised: they come
back as a :class:`~waa.motion.feasibility.Feasibility`. Exceptions are for misuse:
bad arguments, a world the motion room cannot plan for, executing what must not run.
"""

from __future__ import annotations


class MotionError(Exception):
    """Base class of every error raised by ``waa.motion``."""


class InvalidTargetError(MotionError, ValueError):
    """A pose, delta or angle is malformed (wrong shape, non-finite, zero quaternion)."""


class UnsupportedWorldError(MotionError, TypeError):
    """The world exposes no MuJoCo model to plan in (e.g. a real robot without a scene model)."""


class NotExecutableError(MotionError):
    """A proposal was asked to execute but it is infeasible, expired or not densely re-checked."""
