"""Branching: a recorded scripted episode continued from a middle turn by a fresh scripted pilot."""

import json

import numpy as np
import pytest
from PIL import Image

from waa.agents.pilot import Pilot, PilotHandover, make_pilot
from waa.episode.branch import branch_episode
from waa.episode.loop import run_task
from waa.traces import EpisodeTrace
from waa.world import make_world

TASK, INIT = "robosuite/stack", 1


@pytest.fixture(scope="module")
def parent(tmp_path_factory):
    folder = tmp_path_factory.mktemp("stack") / "parent"
    r = run_task(TASK, INIT, make_pilot("scripted"), folder)
    assert r.success, r.failure_reason
    return folder


def poses(world, state) -> np.ndarray:
    """TCP position and both cubes' positions for ``state``."""
    world.set_state(state)
    cubes = [world.data.xpos[world.model.body(b).id] for b in ("cubeA_main", "cubeB_main")]
    return np.stack([world.robot_state().tcp_position, *cubes])


def test_branch_at_a_middle_turn_restores_the_state_and_finishes(parent, tmp_path):
    """The branch starts where the parent was at turn N (poses within 1 mm, same Canvas), names its parent,
    and the scripted pilot finishes it with success."""
    trace = EpisodeTrace.open(parent)
    turn = len(trace) // 2
    r = branch_episode(parent, turn, {"out": str(tmp_path / "branch")}, on_turn=None)
    assert r.success, r.failure_reason
    branch = EpisodeTrace.open(tmp_path / "branch")
    header = json.loads((tmp_path / "branch" / "episode.json").read_text())
    assert header["parent"] == {
        "run_dir": str(parent),
        "turn": turn,
        "inherited": "states/inherited.json",
        "pilot_resumed": True,
    }
    assert branch[0].turn == turn and branch[0].call["name"] == trace.turn(turn).call["name"]
    world = make_world(TASK, INIT)
    try:
        gap = np.abs(poses(world, trace.load_state(trace.turn(turn))) - poses(world, branch.load_state(branch[0])))
    finally:
        world.close()
    assert gap.max() < 1e-3
    a = np.asarray(Image.open(parent / trace.turn(turn).canvas), dtype=int)
    b = np.asarray(Image.open(tmp_path / "branch" / branch[0].canvas), dtype=int)
    assert (np.abs(a - b).max(axis=2) > 40).mean() < 0.01  # same Contact views, overlays and arrow
    assert branch[0].prompt.split("BUDGET")[0] == trace.turn(turn).prompt.split("BUDGET")[0]
    assert branch[0].context["memory"] == trace.turn(turn).context["memory"]
    assert branch.load_final_state()["task"] == TASK and trace.load_final_state() is not None


def test_branch_refuses_a_turn_out_of_range(parent):
    """A turn the parent does not have is a clear error naming the valid range."""
    from waa.config_codec import ConfigError

    with pytest.raises(ConfigError, match=r"out of range: .* has turns 1\.\."):
        branch_episode(parent, 999, on_turn=None)


class HandsOverAt(Pilot):
    """The scripted expert, handing over (as the GUI's take-over does) when turn ``at`` comes."""

    def __init__(self, at: int) -> None:
        self.inner, self.at, self.name = make_pilot("scripted"), at, "scripted"

    def reset(self, instruction):
        self.inner.reset(instruction)

    def resume(self, history, view):
        return self.inner.resume(history, view)

    def act(self, view):
        if view.turn >= self.at:
            raise PilotHandover("human", f"a person took over at turn {view.turn}")
        return self.inner.act(view)


def test_a_hand_over_ends_the_trace_and_its_end_branches_with_the_whole_history(parent, tmp_path):
    """A branch handed over at turn M keeps its final state and session; branching it at M restores that state
    with the memory of both traces, and the scripted pilot finishes the task."""
    trace = EpisodeTrace.open(parent)
    n = len(trace) // 2
    a = branch_episode(parent, n, {"out": str(tmp_path / "a")}, pilot=HandsOverAt(n + 2), on_turn=None)
    assert a.terminated_by == "handed_over" and "took over at turn" in a.failure_reason
    first = EpisodeTrace.open(tmp_path / "a")
    assert [t.turn for t in first] == [n, n + 1] and first.episode["final_session"]
    b = branch_episode(tmp_path / "a", n + 2, {"out": str(tmp_path / "b")}, on_turn=None)
    second = EpisodeTrace.open(tmp_path / "b")
    assert second.episode["parent"]["turn"] == n + 2 and second[0].turn == n + 2
    assert second[0].context["memory"] == trace.turn(n + 2).context["memory"]
    world = make_world(TASK, INIT)
    try:
        gap = np.abs(poses(world, first.load_final_state()) - poses(world, second.load_state(second[0])))
    finally:
        world.close()
    assert gap.max() < 1e-3
    assert b.success, b.failure_reason
