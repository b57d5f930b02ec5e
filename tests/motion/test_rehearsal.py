"""The rehearsal pipeline: planning copy reuse, timing limits, allowances."""

import numpy as np
import pytest

from waa.motion.feasibility import Reason
from waa.motion.rehearsal import controller_speed


def test_controller_speed_follows_the_pd_gains(lift_world):
    """The trackable joint speed is sqrt(kp) * max_joint_step / 2 for the sim world."""
    cfg = lift_world.config
    assert controller_speed(lift_world) == pytest.approx(np.sqrt(cfg.kp) * cfg.max_joint_step / 2)
    assert controller_speed(object()) is None


def test_planned_paths_stay_within_speed_and_limits(lift, lift_world):
    """Every step of a plan is within the scaled trackable speed and the joint limits."""
    st = lift_world.robot_state()
    p = lift.propose(st.tcp_position + [-0.1, 0.2, 0.1])
    assert p.ok
    steps = np.abs(np.diff(p.plan.path, axis=0)) / p.plan.dt
    vmax = lift.config.velocity_limits(controller_speed(lift_world))
    assert np.all(steps <= vmax * 1.05)
    lim = lift_world.joint_limits
    assert np.all(p.plan.path >= lim[:, 0]) and np.all(p.plan.path <= lim[:, 1])


def test_planning_copy_is_reused(lift, lift_world):
    """Two proposals share one planning copy of the model."""
    st = lift_world.robot_state()
    lift.propose(st.tcp_position + [0.0, 0.05, 0.0])
    scene = lift.rehearsal.scene
    lift.propose(st.tcp_position + [0.0, -0.05, 0.0])
    assert lift.rehearsal.scene is scene


def test_grasp_target_needs_an_explicit_allowance(lift, lift_world):
    """A finger landing on the cube is in collision unless the cube is an allowed contact."""
    cube = lift_world.privileged("test: cube pose").object_pose("cube")[0]
    target = cube + [0.0, 0.02, 0.0]  # off-centre along the finger axis: one finger meets the cube
    strict = lift.propose(target, approach_distance=0.05)
    assert not strict.ok and strict.feasibility.reason is Reason.TARGET_IN_COLLISION
    assert strict.feasibility.contacts and all(c.other == "cube" for c in strict.feasibility.contacts)
    allowed = lift.propose(target, approach_distance=0.05, allowed_contacts=("cube",))
    assert allowed.ok and allowed.plan.segments == ["straight", "approach"]
