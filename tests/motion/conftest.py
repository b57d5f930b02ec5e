"""Shared helpers of the motion tests: one world per test module (env builds cost seconds)."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from waa.motion import MotionBackend
from waa.world import make_world

LIFT = "robosuite/lift"
LIBERO = "libero_pro/spatial_swap/0"


@pytest.fixture(scope="module")
def lift_world() -> Iterator:
    world = make_world(LIFT, 0)
    yield world
    world.close()


@pytest.fixture(scope="module")
def libero_world() -> Iterator:
    world = make_world(LIBERO, 0)
    yield world
    world.close()


@pytest.fixture()
def lift(lift_world) -> Iterator[MotionBackend]:
    """A motion backend on the lift world, restored to its init state after each test."""
    snapshot = lift_world.get_state()
    yield MotionBackend(lift_world)
    lift_world.set_state(snapshot)


@pytest.fixture()
def libero(libero_world) -> Iterator[MotionBackend]:
    snapshot = libero_world.get_state()
    yield MotionBackend(libero_world)
    libero_world.set_state(snapshot)


def tcp_rotation(world) -> np.ndarray:
    return Rotation.from_quat(world.robot_state().tcp_quat_xyzw).as_matrix()


def angle_deg(Ra: np.ndarray, Rb: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip((np.trace(Ra.T @ Rb) - 1) / 2, -1, 1))))
