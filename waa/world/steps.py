"""What a world tells its step observers at every control step (control-rate recording).

A :class:`~waa.world.base.World` calls each observer registered with
:meth:`~waa.world.base.World.add_step_observer` just *before* it hands a command to the
controller, so an observer sees the state the command was chosen in together with the command
(the pairing a policy learns from: observation at ``t``, action at ``t``). With no observer
registered nothing is built or called.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from waa.world.base import World


@dataclass(frozen=True)
class StepCommand:
    """The command of one control step.

    Attributes:
        joint_target: Absolute arm joint-position target (rad), shape (7,): the waypoint the
            joint-position controller is driven towards this step.
        gripper_closed: The gripper command (True = close).
        env_action: The action vector handed to the simulator's controller, in its own units
            (robosuite: 7 joint deltas normalised to [-1, 1] by ``max_joint_step``, then the gripper
            command -1 open / +1 close).
    """

    joint_target: NDArray[np.float64]
    gripper_closed: bool
    env_action: NDArray[np.float64]


#: An observer: called with the world and the command about to be stepped.
StepObserver = Callable[["World", StepCommand], None]
