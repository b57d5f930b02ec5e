r"""Time parametrisation of joint paths within velocity and acceleration limits.

The primary method is toppra: a cubic spline :math:`q(s)` through the waypoints
(parametrised by cumulative joint-space arc length) is retimed time-optimally under
:math:`|\dot q_i| \le v_i`, :math:`|\ddot q_i| \le a_i`. A spline can cut or bulge
at sharp corners, so callers re-check the sampled result; :func:`retime_segments` is
the conservative alternative that stops at every waypoint and so stays exactly on
the polyline (a trapezoidal profile per straight segment, also within the limits).

Both return the path sampled at the world's control period, the form
``World.follow_joint_path`` consumes.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import toppra as ta
import toppra.algorithm as algo
import toppra.constraint as constraint
from numpy.typing import ArrayLike, NDArray

from waa.motion.errors import MotionError

logging.getLogger("toppra").setLevel(logging.WARNING)


@dataclass
class TimedPath:
    """A time-parametrised joint path.

    Attributes:
        positions: (N, 7) configurations sampled every ``dt`` seconds; the first is
            the path start, the last exactly its end.
        dt: Sample period (s).
        method: ``toppra`` or ``segments``.
    """

    positions: NDArray[np.float64]
    dt: float
    method: str

    @property
    def duration(self) -> float:
        return (len(self.positions) - 1) * self.dt


def _dedupe(waypoints: NDArray[np.float64]) -> NDArray[np.float64]:
    keep = [0] + [i for i in range(1, len(waypoints)) if np.max(np.abs(waypoints[i] - waypoints[i - 1])) > 1e-9]
    return waypoints[keep]


def _sample(f, duration: float, dt: float, end: NDArray[np.float64]) -> NDArray[np.float64]:
    n = max(1, int(np.ceil(duration / dt - 1e-9)))
    t = np.minimum(np.arange(n + 1) * dt, duration)
    q = np.atleast_2d(f(t))
    q[-1] = end
    return q


def retime_toppra(waypoints: ArrayLike, vmax: ArrayLike, amax: ArrayLike, dt: float, gridpoints: int = 80) -> TimedPath:
    """Time-optimal retiming of a spline through ``waypoints`` with toppra.

    Raises:
        MotionError: toppra found no feasible parametrisation.
    """
    wp = _dedupe(np.asarray(waypoints, dtype=np.float64))
    if len(wp) == 1:
        return TimedPath(wp.copy(), dt, "toppra")
    seg = np.linalg.norm(np.diff(wp, axis=0), axis=1)
    ss = np.concatenate([[0.0], np.cumsum(seg)])
    ss /= ss[-1]
    path = ta.SplineInterpolator(ss, wp)
    v = np.asarray(vmax, dtype=np.float64)
    a = np.asarray(amax, dtype=np.float64)
    cons = [
        constraint.JointVelocityConstraint(np.stack([-v, v], axis=1)),
        constraint.JointAccelerationConstraint(
            np.stack([-a, a], axis=1), discretization_scheme=constraint.DiscretizationType.Interpolation
        ),
    ]
    inst = algo.TOPPRA(cons, path, parametrizer="ParametrizeConstAccel", gridpoints=np.linspace(0, 1, gridpoints))
    traj = inst.compute_trajectory(0.0, 0.0)
    if traj is None:
        raise MotionError("toppra found no time parametrisation within the limits")
    return TimedPath(_sample(traj, float(traj.duration), dt, wp[-1]), dt, "toppra")


def _trapezoid(length: float, vmax: float, amax: float) -> tuple[float, float, float]:
    """Rest-to-rest profile along a segment: (accel time, cruise time, peak speed)."""
    if length * amax <= vmax**2:  # triangle: never reaches vmax
        ta_ = np.sqrt(length / amax)
        return ta_, 0.0, amax * ta_
    ta_ = vmax / amax
    return ta_, length / vmax - ta_, vmax


def retime_segments(waypoints: ArrayLike, vmax: ArrayLike, amax: ArrayLike, dt: float) -> TimedPath:
    """Stop at every waypoint; move along each straight segment with a trapezoidal profile."""
    wp = _dedupe(np.asarray(waypoints, dtype=np.float64))
    v = np.asarray(vmax, dtype=np.float64)
    a = np.asarray(amax, dtype=np.float64)
    out = [wp[:1]]
    for p, q in zip(wp[:-1], wp[1:], strict=True):
        d = q - p
        length = float(np.linalg.norm(d))
        u = np.abs(d) / length
        nz = u > 1e-12
        vs, as_ = float(np.min(v[nz] / u[nz])), float(np.min(a[nz] / u[nz]))
        t1, t2, vp = _trapezoid(length, vs, as_)
        total = 2 * t1 + t2

        def s_of_t(t: NDArray[np.float64], t1=t1, t2=t2, vp=vp, as_=as_, total=total, length=length):
            t = np.atleast_1d(t)
            s = np.where(
                t < t1,
                0.5 * as_ * t**2,
                np.where(t < t1 + t2, 0.5 * as_ * t1**2 + vp * (t - t1), length - 0.5 * as_ * (total - t) ** 2),
            )
            return np.clip(s / length, 0.0, 1.0)

        samples = _sample(lambda t, p=p, d=d, f=s_of_t: p + f(t)[:, None] * d, total, dt, q)
        out.append(samples[1:])
    return TimedPath(np.concatenate(out), dt, "segments")
