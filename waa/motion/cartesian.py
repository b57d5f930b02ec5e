"""Straight-line Cartesian TCP motion, turned into joint waypoints by IK step by step."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.spatial.transform import Rotation, Slerp

from waa.motion.collision import CollisionChecker, Contact, describe_contacts
from waa.motion.feasibility import Reason
from waa.motion.ik import IKSolver

_MAX_JOINT_JUMP = 0.25  # rad between consecutive waypoints: more means IK switched branch


@dataclass
class CartesianResult:
    """Joint waypoints along a straight TCP line (densely collision-checked when ok).

    Attributes:
        collides_after_pct: Share (%) of the line that was free before a collision, as the message
            says it (``None`` when nothing collided).
        out_of_reach: The line broke off where IK found the pose out of reach.
    """

    ok: bool
    waypoints: NDArray[np.float64]
    reason: Reason = Reason.OK
    message: str = ""
    contacts: list[Contact] = field(default_factory=list)
    collides_after_pct: float | None = None
    out_of_reach: bool = False

    def details(self) -> dict[str, Any]:
        """Where the line failed, as :class:`~waa.motion.feasibility.Feasibility` details."""
        return {"collides_after_pct": self.collides_after_pct, "out_of_reach": self.out_of_reach}


def cartesian_path(
    ik: IKSolver,
    checker: CollisionChecker,
    q_start: ArrayLike,
    goal_position: ArrayLike,
    goal_R: ArrayLike,
    step: float = 0.005,
    dense_resolution: float = 0.005,
) -> CartesianResult:
    """Move the TCP from its pose at ``q_start`` along a straight line (rotation slerped)
    to the goal pose, one IK solve per ``step`` metres (and per ~1 degree of rotation)."""
    q0 = np.asarray(q_start, dtype=np.float64)
    p0, R0 = ik.scene.tcp_pose(q0)
    p1 = np.asarray(goal_position, dtype=np.float64)
    R1 = np.asarray(goal_R, dtype=np.float64)
    angle = np.degrees((Rotation.from_matrix(R0).inv() * Rotation.from_matrix(R1)).magnitude())
    n = max(1, int(np.ceil(max(np.linalg.norm(p1 - p0) / step, angle / 1.0))))
    slerp = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([R0, R1])))
    qs = [q0]
    for k in range(1, n + 1):
        s = k / n
        res = ik.solve(p0 + s * (p1 - p0), slerp([s]).as_matrix()[0], qs[-1], restarts=0)
        if not res.ok:
            msg = f"the straight-line motion breaks off after {100 * (k - 1) / n:.0f}%: {res.message}"
            return CartesianResult(False, np.stack(qs), res.reason, msg, out_of_reach=res.out_of_reach)
        if np.max(np.abs(res.q - qs[-1])) > _MAX_JOINT_JUMP:
            msg = f"the straight-line motion needs a joint flip after {100 * (k - 1) / n:.0f}%"
            return CartesianResult(False, np.stack(qs), Reason.JOINT_LIMIT, msg)
        qs.append(res.q)
    path = np.stack(qs)
    if not checker(q0):
        contacts = checker.contacts(q0)
        why = describe_contacts(contacts, checker.scene.names) if contacts else "outside the joint limits"
        return CartesianResult(False, path, Reason.START_IN_COLLISION, f"the start is invalid: {why}", contacts)
    hit = checker.first_invalid(path, dense_resolution)
    if hit is not None:
        i, contacts = hit
        what = describe_contacts(contacts, checker.scene.names) if contacts else "a joint limit"
        reason = Reason.TARGET_IN_COLLISION if i == len(path) - 1 else Reason.PLANNING_FAILED
        pct = f"{100 * max(i - 1, 0) / n:.0f}"
        msg = f"the straight-line motion collides after {pct}%: {what}"
        return CartesianResult(False, path, reason, msg, contacts, collides_after_pct=float(pct))
    return CartesianResult(True, path)
