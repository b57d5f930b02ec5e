"""Demonstration files written by robosuite's own collection code and from our own scripted runs, once per session."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def robosuite_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``demo.hdf5`` of a scripted lift in robosuite's Lift, by ``DataCollectionWrapper`` + ``gather_...`` (~7 s)."""
    from tests.skills.demo_files import robosuite_collection_file

    return robosuite_collection_file(tmp_path_factory.mktemp("robosuite"))


@pytest.fixture(scope="session")
def stove_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A LIBERO-90 layout folder with our scripted "turn on the stove" (libero/90/20) and its trace (~20 s)."""
    from tests.skills.demo_files import libero_run_file

    folder = tmp_path_factory.mktemp("libero")
    libero_run_file(folder)
    return folder


@pytest.fixture(scope="session")
def stove_file(stove_folder: Path) -> Path:
    """The LIBERO-layout file of the stove run."""
    return stove_folder / "libero_90" / "KITCHEN_SCENE3_turn_on_the_stove_demo.hdf5"


@pytest.fixture(scope="session")
def lift_replay(robosuite_file: Path):
    """The robosuite file's one demonstration, replayed with a Canvas at every boundary."""
    from waa.skills.demos import read_hdf5

    (demo,) = read_hdf5(robosuite_file)
    return demo


@pytest.fixture(scope="session")
def stove_replay(stove_file: Path):
    """The stove file's demonstration, replayed with a Canvas at every boundary."""
    from waa.skills.demos import read_hdf5

    (demo,) = read_hdf5(stove_file)
    return demo
