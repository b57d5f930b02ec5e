"""Fixtures shared by the world tests."""

import pytest

from waa.world.robosuite_world import RobosuiteWorld


@pytest.fixture(scope="package")
def lift_world():
    """One robosuite/lift world (init 0) for every world test module that needs one."""
    w = RobosuiteWorld()
    w.reset("robosuite/lift", 0)
    yield w
    w.close()
