"""Settings of a simulated world (:class:`waa.world.sim.SimWorld`)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class SimWorldConfig:
    """Settings of a simulated world."""

    control_freq: int = 20  # controller rate (Hz) of robosuite's joint-position controller
    kp: float = 150.0  # joint stiffness; robosuite's default 50 lags a plan by ~0.1 rad
    # rad ahead of the current angle the controller may be asked for; the PD then tracks up to
    # sqrt(kp) * step / 2 = 1.5 rad/s (0.05 capped plans at 0.31 rad/s, a third of a real Panda)
    max_joint_step: float = 0.25
    settle_steps: int = 60  # max extra steps spent converging at the end of a path
    settle_tol: float = 2e-3  # rad: "reached" when every joint is this close
    gripper_steps: int = 40  # max steps waited for the fingers to settle
    init_settle_steps: int = 10  # steps run after loading an init state (objects settle)
    show_collision_geoms: bool = False

    def __post_init__(self) -> None:
        if self.control_freq <= 0 or self.kp <= 0 or self.max_joint_step <= 0:
            raise ValueError("control_freq, kp and max_joint_step must be positive")
