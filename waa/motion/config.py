"""Typed settings of every motion component, validated on construction."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

# Franka Panda datasheet limits (rad/s, rad/s^2), joints 1..7.
PANDA_MAX_VELOCITY = (2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61)
PANDA_MAX_ACCELERATION = (15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0)


def _positive(**values: float) -> None:
    for name, v in values.items():
        if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a positive finite number, got {v!r}")


@dataclass
class IKConfig:
    """Differential IK (mink) settings.

    Attributes:
        position_tolerance: Converged when the TCP is this close to the target (m).
        angle_tolerance_deg: ... and its orientation this close (degrees).
        max_iterations: Iterations per seed.
        restarts: Extra seeds, Gaussian-perturbed around the current configuration.
        restart_sigma: Standard deviation of that perturbation (rad).
        collision_restarts: Further seeds tried when every converged solution collided.
        dt: Integration step of the velocity IK (s).
        damping: Levenberg-Marquardt damping of the QP.
        stall_iterations: A seed is abandoned after this many iterations without progress.
        seed: RNG seed of the perturbed restarts (results are reproducible).
        max_reach: TCP targets farther than this from the shoulder are out of reach (m);
            the Panda reaches 0.855 m to its flange, plus ~0.1 m of hand.
    """

    position_tolerance: float = 1e-3
    angle_tolerance_deg: float = 0.5
    max_iterations: int = 80
    restarts: int = 4
    restart_sigma: float = 0.35
    collision_restarts: int = 8
    dt: float = 0.2
    damping: float = 1e-4
    stall_iterations: int = 8
    seed: int = 0
    max_reach: float = 0.96

    def __post_init__(self) -> None:
        _positive(
            max_reach=self.max_reach,
            position_tolerance=self.position_tolerance,
            angle_tolerance_deg=self.angle_tolerance_deg,
            restart_sigma=self.restart_sigma,
            dt=self.dt,
            damping=self.damping,
        )
        if self.max_iterations < 1 or self.stall_iterations < 1 or min(self.restarts, self.collision_restarts) < 0:
            raise ValueError("max_iterations and stall_iterations must be >= 1, restarts >= 0")


@dataclass
class CollisionConfig:
    """What counts as a collision in the planning copy.

    Attributes:
        clearance: Robot (and held-object) geoms must stay this far from everything
            else (m); MuJoCo reports pairs closer than this as contacts.
        allow_start_contacts: Objects the gripper already touches in the start
            configuration may stay in contact with the gripper along the plan, so a
            gripper resting on something can move away. Reported in the feasibility.
    """

    clearance: float = 0.003
    allow_start_contacts: bool = True

    def __post_init__(self) -> None:
        if not (math.isfinite(self.clearance) and 0.0 <= self.clearance <= 0.05):
            raise ValueError(f"clearance must be in [0, 0.05] m, got {self.clearance!r}")


@dataclass
class PlannerConfig:
    """Joint-space planning settings.

    Attributes:
        termination: What ends an RRTConnect search: ``iterations`` (``max_iterations``
            of them; repeatable at any machine load) or ``time`` (``timeout`` seconds).
        max_iterations: RRTConnect iterations per search (``iterations`` mode); about
            one second of search on an idle core of this project's machine.
        time_cap: Wall-clock backstop of an ``iterations`` search (s); it only stops a
            search whose iterations became pathologically slow.
        seed: Seed of the first searches (re-set per turn by ``MotionBackend.seed_turn``).
        timeout: RRTConnect time budget (s) in ``time`` mode.
        attempts: RRTConnect runs at most (a simplified path failing the dense re-check,
            or a search timing out, starts another).
        timeout_retries: Searches that time out which are retried (a fresh random tree
            often succeeds where one did not; each costs up to ``timeout``).
        coarse_resolution: OMPL's motion-check resolution (rad along the path).
        dense_resolution: Step of the final dense re-check (rad, max over joints).
        simplify: ``fast`` (OMPL vertex reduction + partial shortcuts), ``full``
            (OMPL's complete simplification, shorter paths, ~5x slower) or ``none``.
        simplify_time: Time budget of the ``full`` simplification (s).
        rrt_range: Maximum RRTConnect extension (rad).
        joint_margin: Planned configurations keep this far from the joint limits (rad).
    """

    termination: str = "iterations"
    max_iterations: int = 400
    time_cap: float = 30.0
    seed: int = 20261213
    timeout: float = 1.0
    attempts: int = 3
    timeout_retries: int = 1
    coarse_resolution: float = 0.02
    dense_resolution: float = 0.005
    simplify: str = "fast"
    simplify_time: float = 0.1
    rrt_range: float = 0.5
    joint_margin: float = 0.01

    def __post_init__(self) -> None:
        if self.termination not in ("iterations", "time"):
            raise ValueError(f"termination must be 'iterations' or 'time', got {self.termination!r}")
        if not isinstance(self.max_iterations, int) or self.max_iterations < 1:
            raise ValueError(f"max_iterations must be an int >= 1, got {self.max_iterations!r}")
        if not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed must be a non-negative int, got {self.seed!r}")
        _positive(
            time_cap=self.time_cap,
            timeout=self.timeout,
            coarse_resolution=self.coarse_resolution,
            dense_resolution=self.dense_resolution,
            simplify_time=self.simplify_time,
            rrt_range=self.rrt_range,
        )
        if self.attempts < 1 or self.timeout_retries < 0:
            raise ValueError("attempts must be >= 1 and timeout_retries >= 0")
        if self.simplify not in ("fast", "full", "none"):
            raise ValueError(f"simplify must be 'fast', 'full' or 'none', got {self.simplify!r}")
        if self.dense_resolution > self.coarse_resolution:
            raise ValueError("dense_resolution must not be coarser than coarse_resolution")
        if not 0 <= self.joint_margin < 0.2:
            raise ValueError("joint_margin must be in [0, 0.2) rad")


@dataclass
class TimingConfig:
    """Time parametrisation (toppra) settings.

    Attributes:
        velocity_scale: Fraction of the Panda's joint velocity limits used.
        acceleration_scale: Fraction of the Panda's joint acceleration limits used.
        max_velocity: Per-joint velocity limits (rad/s) before scaling.
        max_acceleration: Per-joint acceleration limits (rad/s^2) before scaling.
        gridpoints: toppra discretisation points.
    """

    velocity_scale: float = 0.8
    acceleration_scale: float = 0.5
    max_velocity: tuple[float, ...] = PANDA_MAX_VELOCITY
    max_acceleration: tuple[float, ...] = PANDA_MAX_ACCELERATION
    gridpoints: int = 80

    def __post_init__(self) -> None:
        if not (0 < self.velocity_scale <= 1 and 0 < self.acceleration_scale <= 1):
            raise ValueError("velocity_scale and acceleration_scale must be in (0, 1]")
        if len(self.max_velocity) != 7 or len(self.max_acceleration) != 7:
            raise ValueError("max_velocity and max_acceleration need 7 entries (Panda joints)")
        if min(self.max_velocity) <= 0 or min(self.max_acceleration) <= 0:
            raise ValueError("velocity and acceleration limits must be positive")
        if self.gridpoints < 10:
            raise ValueError("gridpoints must be >= 10")


@dataclass
class MotionBounds:
    """Bounds of motions a pilot can request (paper: 3 cm horizontally and 3 cm down,
    8 cm up, 8 cm in total; rotations within +-10 degrees).

    Attributes:
        max_axis: Largest horizontal displacement (length of its x-y part) and largest
            downward displacement (m).
        max_up: Largest upward (+z, base frame) displacement (m).
        max_total: Largest total displacement length (m).
        max_rotation_deg: Largest rotation about tool +Z (degrees).
    """

    max_axis: float = 0.03
    max_up: float = 0.08
    max_total: float = 0.08
    max_rotation_deg: float = 10.0

    def __post_init__(self) -> None:
        _positive(
            max_axis=self.max_axis,
            max_up=self.max_up,
            max_total=self.max_total,
            max_rotation_deg=self.max_rotation_deg,
        )
        if self.max_rotation_deg > 180:
            raise ValueError("max_rotation_deg must be <= 180")


@dataclass
class ExecutionConfig:
    """Execution and gripper reporting settings.

    Attributes:
        position_tolerance: A motion "reached" its target within this TCP distance (m).
        angle_tolerance_deg: ... and this orientation error (degrees).
        empty_grip_opening: A closed gripper with a pad opening below this (m) closed on nothing.
        joint_tolerance: The robot "has moved" (a proposal expired) beyond this joint change (rad).
        object_tolerance: ... or when an object moved more than this (m).
        cartesian_step: Spacing of IK waypoints along straight Cartesian motions (m).
    """

    position_tolerance: float = 0.005
    angle_tolerance_deg: float = 2.0
    empty_grip_opening: float = 0.004
    joint_tolerance: float = 0.01
    object_tolerance: float = 0.005
    cartesian_step: float = 0.005

    def __post_init__(self) -> None:
        _positive(
            position_tolerance=self.position_tolerance,
            angle_tolerance_deg=self.angle_tolerance_deg,
            empty_grip_opening=self.empty_grip_opening,
            joint_tolerance=self.joint_tolerance,
            object_tolerance=self.object_tolerance,
            cartesian_step=self.cartesian_step,
        )


@dataclass
class MotionConfig:
    """Every motion setting in one place."""

    ik: IKConfig = field(default_factory=IKConfig)
    collision: CollisionConfig = field(default_factory=CollisionConfig)
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    timing: TimingConfig = field(default_factory=TimingConfig)
    bounds: MotionBounds = field(default_factory=MotionBounds)
    execution: ExecutionConfig = field(default_factory=ExecutionConfig)

    def velocity_limits(self, controller_limit: float | None = None) -> np.ndarray:
        """Scaled joint velocity limits, capped by what the world's controller can track (rad/s)."""
        v = np.asarray(self.timing.max_velocity) * self.timing.velocity_scale
        if controller_limit is not None:
            v = np.minimum(v, controller_limit * self.timing.velocity_scale)
        return v

    def acceleration_limits(self) -> np.ndarray:
        return np.asarray(self.timing.max_acceleration) * self.timing.acceleration_scale
