"""Bounded local motions executed directly on the robot, and the gripper.

Translations are shortened along their own direction to the bounds
(:class:`~waa.motion.config.MotionBounds`: horizontal length, downward, upward, total); rotations about
tool +Z are clipped to +-max_rotation_deg. Each motion is a straight Cartesian TCP line
(orientation kept for translations), solved by IK step by step, collision-checked with
the held object attached and the same allowances as plans, timed, densely re-checked,
then executed. Nothing runs when any of that fails.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation

from waa.motion.cartesian import cartesian_path
from waa.motion.config import MotionBounds
from waa.motion.errors import InvalidTargetError
from waa.motion.execute import ExecutionReport, run_plan
from waa.motion.feasibility import Feasibility, Reason
from waa.motion.rehearsal import Plan, Rehearsal
from waa.motion.validate import as_position
from waa.perception.grounding.sim_names import PRIVILEGED_KEY


def clamp_translation(delta: ArrayLike, bounds: MotionBounds) -> tuple[NDArray[np.float64], str]:
    """Shorten a base-frame displacement along its direction to fit the bounds.

    The horizontal bound applies to the length of the displacement's horizontal part
    (not to x and y separately, which would let a diagonal reach 4.2 cm); downward and
    upward motion and the total length have their own bounds.

    Returns:
        The applied displacement and a note (empty when nothing was shortened).
    """
    d = np.asarray(delta, dtype=np.float64)
    if d.shape != (3,) or not np.all(np.isfinite(d)):
        raise InvalidTargetError(f"a displacement must be 3 finite numbers (metres), got {delta!r}")
    horizontal = float(np.hypot(d[0], d[1]))
    vertical_limit = bounds.max_up if d[2] > 0 else bounds.max_axis
    norm = float(np.linalg.norm(d))
    scale = 1.0
    if horizontal > bounds.max_axis:
        scale = bounds.max_axis / horizontal
    if abs(d[2]) > vertical_limit:
        scale = min(scale, vertical_limit / abs(d[2]))
    if norm * scale > bounds.max_total:
        scale = bounds.max_total / norm
    if scale >= 1.0:
        return d, ""
    applied = d * scale
    note = (
        f"shortened from {norm * 100:.1f} cm to {np.linalg.norm(applied) * 100:.1f} cm "
        "along the same direction "
        f"(bounds: {bounds.max_axis * 100:.0f} cm horizontally or down, {bounds.max_up * 100:.0f} cm up, "
        f"{bounds.max_total * 100:.0f} cm in total)"
    )
    return applied, note


def clamp_rotation(angle_deg: float, bounds: MotionBounds) -> tuple[float, str]:
    """Clip a rotation about tool +Z to +-max_rotation_deg; returns (angle, note)."""
    try:
        a = float(angle_deg)
    except (TypeError, ValueError) as exc:
        raise InvalidTargetError(f"angle_deg must be a number, got {angle_deg!r}") from exc
    if not np.isfinite(a):
        raise InvalidTargetError(f"angle_deg must be finite, got {angle_deg!r}")
    lim = bounds.max_rotation_deg
    if abs(a) <= lim:
        return a, ""
    clipped = float(np.clip(a, -lim, lim))
    return clipped, f"rotation clipped from {a:.1f} to {clipped:.1f} deg (bound +-{lim:.0f} deg)"


@dataclass
class LocalMotionReport:
    """Outcome of a bounded local motion.

    Attributes:
        executed: The robot moved (the motion was feasible).
        requested: Requested displacement (m, base frame) or angle (deg).
        applied: What was planned after bounding.
        note: Why the request was shortened, empty when it was not.
        feasibility: Planning verdict; when not ok, nothing moved.
        execution: What happened when it ran.
        resting_on: What the message says the held object rests on (labels: privileged), when it
            says so (a lowering that set it down, or found it already resting).
    """

    executed: bool
    requested: list[float]
    applied: list[float]
    note: str
    feasibility: Feasibility
    execution: ExecutionReport | None = None
    message: str = field(default="")
    resting_on: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly form (for feedback and traces)."""
        return {
            "executed": self.executed,
            "requested": [round(float(x), 4) for x in self.requested],
            "applied": [round(float(x), 4) for x in self.applied],
            "note": self.note,
            "feasibility": self.feasibility.to_dict(),
            "execution": None if self.execution is None else self.execution.to_dict(),
            "message": self.message,
            "rests": bool(self.resting_on),
            PRIVILEGED_KEY: {"resting_on": list(self.resting_on)},
        }


def _move_to(
    r: Rehearsal, position: NDArray[np.float64], R: NDArray[np.float64], allowed: tuple[str, ...]
) -> tuple[Feasibility, ExecutionReport | None]:
    scene = r.sync(True)
    start = r.checker(())
    loose = r.checker(allowed) if allowed else start
    path = cartesian_path(
        r.ik,
        loose,
        scene.q_current,
        position,
        R,
        r.config.execution.cartesian_step,
        r.config.planner.dense_resolution,
    )
    if not path.ok:
        return Feasibility.failure(path.reason, path.message, path.contacts, **path.details()), None
    timed = r.time_and_check(path.waypoints, loose)
    if timed is None:
        return Feasibility.failure(Reason.PLANNING_FAILED, "the timed motion fails the dense collision re-check"), None
    plan = Plan(timed.positions, timed.dt, [path.waypoints], ["cartesian"], True)
    planned = set(allowed) | set(start.start_contacts) | ({scene.held.label} if scene.held else set())
    report = run_plan(r.world, plan, position, R, planned, r.config.execution, scene.names)
    return Feasibility.success(f"feasible: straight Cartesian motion, {plan.duration:.1f} s"), report


def move_tcp_delta(
    r: Rehearsal, delta_xyz_m: ArrayLike, frame: str = "base", allowed_contacts: tuple[str, ...] = ()
) -> LocalMotionReport:
    """Translate the TCP by a bounded displacement, keeping its orientation."""
    st = r.world.robot_state()
    R = Rotation.from_quat(st.tcp_quat_xyzw).as_matrix()
    d = as_position(delta_xyz_m, "delta_xyz_m")
    if frame not in ("base", "tool"):
        raise InvalidTargetError(f"frame must be 'base' or 'tool', got {frame!r}")
    d_base = R @ d if frame == "tool" else d
    applied, note = clamp_translation(d_base, r.config.bounds)
    feas, rep = _move_to(r, st.tcp_position + applied, R, tuple(allowed_contacts))
    msg = "; ".join(x for x in (note, rep.message if rep else f"nothing moved: {feas.message}") if x)
    return LocalMotionReport(rep is not None, d_base.tolist(), applied.tolist(), note, feas, rep, msg)


def rotate_tcp_delta(r: Rehearsal, angle_deg: float, allowed_contacts: tuple[str, ...] = ()) -> LocalMotionReport:
    """Rotate about the current tool +Z (right-handed, bounded), keeping the TCP position."""
    angle, note = clamp_rotation(angle_deg, r.config.bounds)
    st = r.world.robot_state()
    R = Rotation.from_quat(st.tcp_quat_xyzw).as_matrix() @ Rotation.from_euler("z", angle, degrees=True).as_matrix()
    feas, rep = _move_to(r, st.tcp_position, R, tuple(allowed_contacts))
    msg = "; ".join(x for x in (note, rep.message if rep else f"nothing moved: {feas.message}") if x)
    return LocalMotionReport(rep is not None, [float(angle_deg)], [angle], note, feas, rep, msg)


@dataclass
class GripperReport:
    """Outcome of a gripper command.

    Attributes:
        closed: The command (True = close).
        opening: Final finger-pad distance (m).
        settled: The fingers came to rest.
        empty: Closed with an opening below the threshold: it closed on nothing.
        holding: Label of the object touching both fingers after closing, if any. It
            comes from the simulator's contacts (the planning scene attaches it), so
            it is for the harness and traces, not for the pilot's feedback text.
        message: One line for the pilot.
    """

    closed: bool
    opening: float
    settled: bool
    empty: bool
    holding: str | None
    message: str

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly form; ``holding`` is left out (simulator knowledge, see above)."""
        return {
            "closed": self.closed,
            "opening_m": round(self.opening, 4),
            "settled": self.settled,
            "empty": self.empty,
            "message": self.message,
        }


def set_gripper(r: Rehearsal, closed: bool) -> GripperReport:
    """Open or close the gripper, wait for the fingers to settle, and report the opening."""
    res = r.world.set_gripper(bool(closed))
    empty = bool(closed) and res.opening < r.config.execution.empty_grip_opening
    held = r.sync(True).held if closed else None
    holding = held.label if held else None
    if not closed:
        msg = f"opened to {res.opening * 100:.1f} cm"
    elif empty:
        msg = f"closed on nothing (opening {res.opening * 1000:.1f} mm)"
    else:
        msg = f"closed to {res.opening * 100:.1f} cm; closing alone does not prove a grasp"
    if not res.settled:
        msg += " (fingers still moving)"
    return GripperReport(bool(closed), float(res.opening), res.settled, empty, holding, msg)
