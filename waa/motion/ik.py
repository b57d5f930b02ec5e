r"""Inverse kinematics of the TCP (finger-pad midpoint) with ``mink``.

Only the 7 arm joints move: every other degree of freedom (objects, fingers) is frozen
with an equality constraint. mink solves one damped QP per iteration,

.. math:: \min_{\Delta q} \tfrac12 \|J \Delta q + e\|_W^2 + \lambda \|\Delta q\|^2
          \ \text{s.t. joint limits},\ \Delta q_{\text{frozen}} = 0,

and never reports an unreachable pose itself, so a seed is stopped when its residual
stops falling ("stalled") and judged by the residual it reached. Seeds: the current
configuration first, then Gaussian perturbations of it (uniform seeds stall far more).
Converged solutions are rejected when they collide, and the next seed is tried.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mink
import numpy as np
from numpy.typing import ArrayLike, NDArray

from waa.motion.collision import CollisionChecker, Contact, describe_contacts
from waa.motion.config import IKConfig
from waa.motion.feasibility import Reason
from waa.motion.scene import PlanningScene

_LIMIT_EPS = 2e-3  # rad: a joint this close to its limit counts as "at the limit"


@dataclass
class IKResult:
    """IK outcome.

    Attributes:
        ok: A converged, collision-free (when checked) configuration was found.
        q: That configuration, else the best attempt (lowest residual).
        position_error: TCP distance to the target at ``q`` (m).
        angle_error_deg: Orientation error at ``q`` (degrees).
        reason: :class:`Reason` code (``OK`` when ok).
        message: Human-readable verdict.
        contacts: Contacts of the best colliding solution (``TARGET_IN_COLLISION``).
        seeds: Seeds tried.
        out_of_reach: No solution although the target lies within the arm's reach (``UNREACHABLE``
            for a target beyond that reach leaves it ``False``).
    """

    ok: bool
    q: NDArray[np.float64]
    position_error: float
    angle_error_deg: float
    reason: Reason
    message: str
    contacts: list[Contact] = field(default_factory=list)
    seeds: int = 0
    out_of_reach: bool = False


def rotation_angle_deg(Ra: NDArray[np.float64], Rb: NDArray[np.float64]) -> float:
    """Angle of the rotation taking ``Ra`` to ``Rb`` (degrees)."""
    c = (np.trace(Ra.T @ Rb) - 1.0) / 2.0
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


class IKSolver:
    """TCP IK in a planning scene."""

    def __init__(self, scene: PlanningScene, config: IKConfig | None = None) -> None:
        self.scene = scene
        self.config = config or IKConfig()
        m = scene.model
        self.configuration = mink.Configuration(m)
        site = m.site(scene.site_id).name
        self.task = mink.FrameTask(site, "site", position_cost=1.0, orientation_cost=0.5, lm_damping=1e-3)
        frozen = sorted(set(range(m.nv)) - set(int(i) for i in scene.arm_dof_adr))
        self.constraints = [mink.DofFreezingTask(m, dof_indices=frozen)] if frozen else []
        self.limits = [mink.ConfigurationLimit(m)]
        # Limited 1-DoF joints: a frozen one resting a hair outside its range (a fully open finger
        # reads -0.04004 against -0.04) makes every limit QP infeasible, so seeds are clipped in.
        lim = [j for j in range(m.njnt) if m.jnt_limited[j] and m.jnt_type[j] in (2, 3)]
        self._lim_adr = np.array([m.jnt_qposadr[j] for j in lim], dtype=int)
        self._lim_lo = np.array([m.jnt_range[j][0] for j in lim], dtype=np.float64)
        self._lim_hi = np.array([m.jnt_range[j][1] for j in lim], dtype=np.float64)
        self.iterations = 0
        # Shoulder (joint 2 axis) in the base frame: targets beyond max_reach from it are out of reach.
        j2 = int(m.jnt_bodyid[int(np.flatnonzero(m.jnt_qposadr == scene.arm_qpos_adr[1])[0])])
        scene.set_arm(scene.q_current)
        Rb, tb = scene.T_base_world[:3, :3], scene.T_base_world[:3, 3]
        self.shoulder = Rb @ scene.data.xpos[j2] + tb

    def _errors(self, position: NDArray[np.float64], R: NDArray[np.float64]) -> tuple[float, float]:
        d = self.configuration.data
        T = np.eye(4)
        T[:3, :3] = d.site_xmat[self.scene.site_id].reshape(3, 3)
        T[:3, 3] = d.site_xpos[self.scene.site_id]
        p, Rq = self.scene.tcp_from_site(T)
        return float(np.linalg.norm(p - position)), rotation_angle_deg(Rq, R)

    def _descend(self, q0: NDArray[np.float64], position: NDArray[np.float64], R: NDArray[np.float64]):
        cfg, c = self.configuration, self.config
        full = self.scene.data.qpos.copy()
        full[self.scene.arm_qpos_adr] = q0
        full[self._lim_adr] = np.clip(full[self._lim_adr], self._lim_lo, self._lim_hi)
        cfg.update(full)
        best = (np.inf, 0.0, 0.0, q0.copy())
        stall = 0
        for _ in range(c.max_iterations):
            pe, ae = self._errors(position, R)
            score = pe + np.radians(ae) * 0.1  # 1 deg ~ 1.7 mm
            if score < best[0] * 0.99:
                stall = 0
            else:
                stall += 1
            if score < best[0]:
                best = (score, pe, ae, cfg.q[self.scene.arm_qpos_adr].copy())
            if (pe <= c.position_tolerance and ae <= c.angle_tolerance_deg) or stall >= c.stall_iterations:
                break
            try:
                v = mink.solve_ik(
                    cfg,
                    [self.task],
                    c.dt,
                    "daqp",
                    damping=c.damping,
                    limits=self.limits,
                    constraints=self.constraints,
                )
            except mink.NoSolutionFound:
                break  # an infeasible QP (e.g. a seed on a limit) ends this seed like a stall
            cfg.integrate_inplace(v, c.dt)
            self.iterations += 1
        return best[1], best[2], best[3]

    def solve(
        self,
        position: ArrayLike,
        R_base: ArrayLike,
        q_seed: ArrayLike,
        checker: CollisionChecker | None = None,
        restarts: int | None = None,
    ) -> IKResult:
        """Solve for a TCP pose in the base frame.

        Args:
            position: Target TCP position (m, base frame).
            R_base: Target tool rotation (3x3, base frame).
            q_seed: First seed (normally the current arm configuration).
            checker: When given, solutions that collide are rejected.
            restarts: Perturbed seeds after the first (default: the config's).
        """
        c = self.config
        position = np.asarray(position, dtype=np.float64)
        R = np.asarray(R_base, dtype=np.float64)
        q_seed = np.asarray(q_seed, dtype=np.float64)
        self.task.set_target(mink.SE3.from_matrix(self.scene.site_target(position, R)))
        lo, hi = self.scene.joint_limits[:, 0], self.scene.joint_limits[:, 1]
        rng = np.random.default_rng(c.seed)
        best: tuple[float, float, float, NDArray[np.float64]] | None = None
        collided: tuple[NDArray[np.float64], float, float, list[Contact]] | None = None
        seeds = 0
        base = (c.restarts if restarts is None else restarts) + 1
        extra = c.collision_restarts if restarts != 0 else 0
        for k in range(base + extra):
            if k >= base and collided is None:
                break  # extra seeds only when every converged solution so far collided
            sigma = c.restart_sigma * (2.0 if k >= base else 1.0)  # look for other IK branches
            q0 = q_seed if k == 0 else np.clip(q_seed + rng.normal(0, sigma, 7), lo + 0.05, hi - 0.05)
            seeds += 1
            pe, ae, q = self._descend(q0, position, R)
            q = np.clip(q, lo, hi)
            if pe <= c.position_tolerance * 1.5 and ae <= c.angle_tolerance_deg * 1.5:
                if checker is None or checker(q):
                    return IKResult(True, q, pe, ae, Reason.OK, "IK converged", [], seeds)
                if collided is None:
                    collided = (q, pe, ae, checker.contacts(q))
            score = pe + np.radians(ae) * 0.1
            if best is None or score < best[0]:
                best = (score, pe, ae, q)
        if collided is not None:
            q, pe, ae, contacts = collided
            msg = f"the target pose is in collision: {describe_contacts(contacts, self.scene.names)}"
            return IKResult(False, q, pe, ae, Reason.TARGET_IN_COLLISION, msg, contacts, seeds)
        assert best is not None
        _, pe, ae, q = best
        residual = f"best residual {pe * 100:.1f} cm / {ae:.1f} deg after {seeds} seeds"
        reach = float(np.linalg.norm(position - self.shoulder))
        if reach > c.max_reach:
            msg = (
                f"the target is {reach:.2f} m from the shoulder, beyond the arm's {c.max_reach:.2f} m reach "
                f"({residual})"
            )
            return IKResult(False, q, pe, ae, Reason.UNREACHABLE, msg, [], seeds)
        at_limit = [i + 1 for i in range(7) if q[i] - lo[i] < _LIMIT_EPS or hi[i] - q[i] < _LIMIT_EPS]
        if at_limit:
            joints = ", ".join(f"joint {j}" for j in at_limit)
            msg = f"the target needs {joints} past its limit ({residual})"
            return IKResult(False, q, pe, ae, Reason.JOINT_LIMIT, msg, [], seeds)
        msg = f"the target pose is out of reach ({residual})"
        return IKResult(False, q, pe, ae, Reason.UNREACHABLE, msg, [], seeds, out_of_reach=True)
