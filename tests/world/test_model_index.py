"""Tests of waa.world.model_index: a scene's robot parts, base frame and labels."""

import mujoco
import numpy as np
import pytest

from waa.world.errors import SimulatorError
from waa.world.model_index import ARM_DOF, index_model, root_label


def test_the_lift_scene_is_indexed(lift_world):
    """Seven arm joints inside their limits, the base frame's inverse, the cube and the robot labelled."""
    index = index_model(lift_world.model, lift_world.data)
    q = lift_world.data.qpos[index.arm_qpos_adr]
    assert len(index.arm_joint_ids) == ARM_DOF and np.all(q >= index.joint_limits[:, 0] - 1e-6)
    assert np.allclose(index.T_world_base @ index.T_base_world, np.eye(4))
    assert "cube" in index.geom_labels and index.robot_geom[index.pad_geom_ids].all()
    assert sum(index.robot_geom) == sum(label == "robot" for label in index.geom_labels)


def test_top_level_body_names_the_label():
    """A nested body is labelled by its top-level body, without the ``_main`` suffix; robot parts are ``robot``."""
    xml = """<mujoco><worldbody>
      <body name="bowl_main"><geom size="0.1"/><body name="rim"><geom size="0.05"/></body></body>
      <body name="gripper0_hand"><geom size="0.1"/></body></worldbody></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    labels = [root_label(m, b) for b in range(m.nbody)]
    assert labels[1:] == ["bowl", "bowl", "robot"]


def test_a_scene_without_the_arm_is_refused():
    """A model with no Panda joints is refused with the joints it looked for."""
    m = mujoco.MjModel.from_xml_string("<mujoco><worldbody><geom size='1'/></worldbody></mujoco>")
    with pytest.raises(SimulatorError, match=r"no Panda arm joints robot0_joint1\.\.7"):
        index_model(m, mujoco.MjData(m))
