"""One entry point per world: propose, execute, move locally, operate the gripper."""

from __future__ import annotations

import hashlib
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.spatial.transform import Rotation

from waa.motion.config import MotionConfig
from waa.motion.execute import ExecutionReport, execute_proposal, lower_held
from waa.motion.local import (
    GripperReport,
    LocalMotionReport,
    clamp_translation,
    move_tcp_delta,
    rotate_tcp_delta,
    set_gripper,
)
from waa.motion.proposal import Proposal
from waa.motion.rehearsal import Rehearsal
from waa.motion.validate import as_position
from waa.world.protocol import MujocoWorld


class MotionBackend:
    """The motion room's facade for one live world (see :mod:`waa.motion`).

    Args:
        world: A MuJoCo-backed world (``SimWorld``): its ``model``/``data`` are copied
            for planning, never modified.
        config: All motion settings.
    """

    def __init__(self, world: MujocoWorld, config: MotionConfig | None = None) -> None:
        self.rehearsal = Rehearsal(world, config)
        #: Planner seed set by the latest :meth:`seed_turn` (the config's seed until then).
        self.turn_seed: int = self.rehearsal.planner.seed

    def seed_turn(self, task: str, init_index: int, turn: int) -> int:
        """Seed this turn's motion planning from the task name, init index and turn number.

        The seed is the first four bytes of ``sha256("task|init_index|turn")`` (so it is the
        same in every process and run); the planner's searches in this turn are seeded from
        it in order. Returns the seed, for the trace.
        """
        if not isinstance(task, str) or not task:
            raise ValueError(f"seed_turn needs the task name, got {task!r}")
        for name, v in (("init_index", init_index), ("turn", turn)):
            if not isinstance(v, int) or isinstance(v, bool) or v < 0:
                raise ValueError(f"seed_turn needs a non-negative int {name}, got {v!r}")
        digest = hashlib.sha256(f"{task}|{init_index}|{turn}".encode()).digest()
        self.turn_seed = int.from_bytes(digest[:4], "big") % (2**31 - 1)
        self.rehearsal.planner.set_seed(self.turn_seed)
        return self.turn_seed

    @property
    def world(self) -> Any:
        return self.rehearsal.world

    @property
    def config(self) -> MotionConfig:
        return self.rehearsal.config

    def propose(
        self,
        position: ArrayLike,
        quat_xyzw: ArrayLike | None = None,
        approach_distance: float = 0.0,
        allowed_contacts: tuple[str, ...] | list[str] = (),
    ) -> Proposal:
        """Rehearse a TCP target (base frame); the robot does not move."""
        return Proposal(self.rehearsal, position, quat_xyzw, approach_distance, tuple(allowed_contacts))

    def execute(self, proposal: Proposal) -> ExecutionReport:
        """Run a feasible, unexpired proposal (raises :class:`NotExecutableError` otherwise)."""
        return execute_proposal(proposal)

    def move_tcp_delta(
        self,
        delta_xyz_m: ArrayLike,
        frame: str = "base",
        allowed_contacts: tuple[str, ...] = (),
        rest: bool = False,
    ) -> LocalMotionReport:
        """Bounded straight TCP translation, orientation kept (moves the robot).

        With ``rest``, a base-frame translation that goes down (at least as much as sideways)
        while an object is held lowers it onto what lies below (:func:`~waa.motion.execute.lower_held`):
        it may end with the object resting there, and stops where the object comes to rest."""
        if rest and frame == "base":
            d = as_position(delta_xyz_m, "delta_xyz_m")
            if d[2] < 0 and float(np.hypot(d[0], d[1])) <= -d[2]:
                rep = self._lower_held(d, tuple(allowed_contacts))
                if rep is not None:
                    return rep
        return move_tcp_delta(self.rehearsal, delta_xyz_m, frame, tuple(allowed_contacts))

    def _lower_held(self, d: np.ndarray, allowed: tuple[str, ...]) -> LocalMotionReport | None:
        r = self.rehearsal
        st = r.world.robot_state()
        applied, note = clamp_translation(d, r.config.bounds)  # the same bounds as every translation
        R = Rotation.from_quat(st.tcp_quat_xyzw).as_matrix()
        res = lower_held(r, st.tcp_position + applied, R, allowed)
        if res is None:
            return None
        ran = applied * res.fraction
        msg = "; ".join(x for x in (note, res.message) if x)
        on = list(res.resting_on) if res.rests else []
        return LocalMotionReport(
            res.execution is not None, d.tolist(), ran.tolist(), note, res.feasibility, res.execution, msg, on
        )

    def rotate_tcp_delta(self, angle_deg: float, allowed_contacts: tuple[str, ...] = ()) -> LocalMotionReport:
        """Bounded rotation about tool +Z, position kept (moves the robot)."""
        return rotate_tcp_delta(self.rehearsal, angle_deg, tuple(allowed_contacts))

    def open_gripper(self) -> GripperReport:
        return set_gripper(self.rehearsal, False)

    def close_gripper(self) -> GripperReport:
        return set_gripper(self.rehearsal, True)
