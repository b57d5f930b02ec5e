"""Tests for the task registry."""

import pytest

from waa.world.errors import InitIndexError, UnknownTaskError
from waa.world.registry import all_tasks, get_task, suite_names

ALL = all_tasks()
PAPER_SPLITS = [f"libero_pro/{k}_{p}" for k in ("object", "goal", "spatial") for p in ("swap", "task")]


@pytest.mark.parametrize("spec", ALL, ids=[t.name for t in ALL])
def test_every_task_loads_with_instruction(spec):
    """Every registered task names its instruction and its init states."""
    assert get_task(spec.name) is spec
    assert len(spec.instruction.split()) >= 3
    assert spec.num_init_states >= 1
    if spec.family != "robosuite":
        assert spec.num_init_states == 50


def test_paper_splits_have_ten_tasks():
    """The six LIBERO-Pro splits of the paper and LIBERO-90 are all registered."""
    for split in PAPER_SPLITS:
        assert len(all_tasks(split)) == 10, split
    assert len(all_tasks("libero/90")) == 90
    assert {t.name for t in all_tasks("robosuite")} == {
        "robosuite/lift",
        "robosuite/stack",
        "robosuite/restack",
    }
    assert set(PAPER_SPLITS) <= set(suite_names())


def test_instruction_comes_from_bddl_not_task_language():
    """Perturbed suites use the parsed BDDL instruction (it differs from LIBERO's Task.language)."""
    spec = get_task("libero_pro/spatial_task/0")
    assert "not between" in spec.instruction


def test_unknown_task_suggests_closest():
    """A misspelt task name lists the closest valid names."""
    with pytest.raises(UnknownTaskError, match=r"'libero_pro/spatial_swp/3'; closest: libero_pro/spatial_swap/3,"):
        get_task("libero_pro/spatial_swp/3")


def test_unknown_suite_lists_suites():
    """An unknown suite lists the valid suites."""
    with pytest.raises(UnknownTaskError, match="libero_pro/goal_swap"):
        all_tasks("libero_pro/goals")


@pytest.mark.parametrize("bad", [-1, 50, 1000])
def test_init_index_out_of_range_names_valid_range(bad):
    """An init index out of range says the valid range."""
    with pytest.raises(InitIndexError, match=r"valid indices are 0\.\.49"):
        get_task("libero_pro/goal_swap/2").check_init_index(bad)


def test_init_index_must_be_int():
    """A non-integer init index is refused."""
    with pytest.raises(InitIndexError, match="integer"):
        get_task("robosuite/lift").check_init_index(1.5)  # type: ignore[arg-type]
