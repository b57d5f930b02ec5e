"""The human pilot and the switchable wrapper: a person's call in, pause, take over and hand back as hand-overs."""

from __future__ import annotations

import threading
import time

import pytest

from tests.gui.synthetic import canvas
from waa.agents.human import HumanChannel, HumanPilot, SwitchablePilot, Takeover
from waa.agents.pilot import Pilot, PilotAction, PilotError, PilotHandover, PilotView, make_pilot
from waa.models.coordinates import get_profile


class CountingAgent(Pilot):
    """An agent that opens the gripper every turn and counts its turns and resets."""

    name = "counting"

    def __init__(self) -> None:
        self.acted, self.resets = 0, 0

    def reset(self, instruction: str) -> None:
        self.resets += 1

    def act(self, view: PilotView) -> PilotAction:
        self.acted += 1
        return PilotAction("open_gripper", {})


def _view(turn: int = 1) -> PilotView:
    return PilotView(turn, "lift the block", "BUDGET: ...", canvas(), get_profile("pixel_xy"), "", [])


def _in_thread(fn):
    out: dict = {}
    t = threading.Thread(target=lambda: out.setdefault("v", _catch(fn)), daemon=True)
    t.start()
    return t, out


def _catch(fn):
    try:
        return fn()
    except Exception as e:
        return e


def _until(cond, timeout: float = 10.0) -> None:
    end = time.monotonic() + timeout
    while not cond():
        assert time.monotonic() < end, "condition not reached"
        time.sleep(0.005)


def test_human_pilot_is_registered_and_waits_for_the_persons_call():
    """act() publishes the view as awaiting and returns the submitted call, marked as a person's turn."""
    pilot = make_pilot("human")
    seen = []
    pilot.channel.listeners.append(lambda v, awaiting: seen.append((v.turn, awaiting)))
    t, out = _in_thread(lambda: pilot.act(_view(3)))
    _until(lambda: pilot.channel.waiting)
    pilot.channel.submit(PilotAction("close_gripper", {}))
    t.join(5)
    assert out["v"].name == "close_gripper" and out["v"].usage["human_turns"] == 1
    assert seen == [(3, True)]


def test_submit_without_a_waiting_turn_and_close_are_errors():
    """A call nobody waits for is refused; closing ends a waiting turn; without a GUI the pilot refuses to wait."""
    channel = HumanChannel()
    with pytest.raises(PilotError, match="no turn is waiting"):
        channel.submit(PilotAction("open_gripper", {}))
    with pytest.raises(PilotError, match="waa gui"):
        HumanPilot(channel).act(_view())
    channel.listeners.append(lambda v, awaiting: None)
    pilot = HumanPilot(channel)
    t, out = _in_thread(lambda: pilot.act(_view()))
    _until(lambda: channel.waiting)
    pilot.close()
    t.join(5)
    assert isinstance(out["v"], PilotError) and "episode ended" in str(out["v"])


def test_agent_segment_is_held_while_paused_and_hands_over_when_taken_over():
    """A paused agent does not act; taking over ends its segment with a hand-over to the person."""
    agent = CountingAgent()
    pilot = SwitchablePilot(agent)
    pilot.reset("lift the block")
    assert pilot.act(_view(1)).name == "open_gripper" and agent.acted == 1
    pilot.pause()
    t, out = _in_thread(lambda: pilot.act(_view(2)))
    time.sleep(0.05)
    assert t.is_alive() and agent.acted == 1, "a paused agent does not act"
    pilot.take_over()
    t.join(5)
    assert isinstance(out["v"], PilotHandover) and out["v"].to == "human" and agent.acted == 1
    assert "took over from counting at turn 2" in str(out["v"])
    assert pilot.describe()["takeover"] == "human" and pilot.name == "counting"


def test_person_segment_takes_calls_until_handed_back():
    """A person's segment returns the person's calls (marked as theirs) and hands over to the agent on hand-back."""
    control = Takeover()
    control.set(human=True)
    agent = CountingAgent()
    pilot = SwitchablePilot(agent, control=control, owner="human")
    pilot.reset("lift the block")
    assert agent.resets == 0, "the agent is not started in the person's segment"
    t, out = _in_thread(lambda: pilot.act(_view(4)))
    _until(lambda: pilot.channel.waiting)
    pilot.channel.submit(PilotAction("close_gripper", {}))
    t.join(5)
    assert out["v"].name == "close_gripper" and out["v"].usage["human_turns"] == 1
    t, out = _in_thread(lambda: pilot.act(_view(5)))
    _until(lambda: pilot.channel.waiting)
    pilot.hand_back()
    t.join(5)
    assert isinstance(out["v"], PilotHandover) and out["v"].to == "counting" and agent.acted == 0
    assert pilot.name == "human" and pilot.describe() == {"name": "human", "took_over_from": {"name": "counting"}}


def test_closing_ends_a_paused_agent_and_owner_is_checked():
    """Stopping the episode while the agent is held ends its turn with the reason; a bad owner is refused."""
    pilot = SwitchablePilot(CountingAgent())
    pilot.pause()
    t, out = _in_thread(lambda: pilot.act(_view(1)))
    time.sleep(0.05)
    pilot.channel.close("stopped from the GUI")
    pilot.control.set()
    t.join(5)
    assert isinstance(out["v"], PilotError) and "stopped from the GUI" in str(out["v"])
    with pytest.raises(ValueError, match="owner must be"):
        SwitchablePilot(CountingAgent(), owner="robot")


def test_switchable_pilot_lets_the_agent_catch_up_on_a_branch():
    """resume() is the agent's: a branch handed to it continues its own recorded plan."""

    class Resuming(CountingAgent):
        def resume(self, history, view):
            self.history = history
            return True

    agent = Resuming()
    history = [("open_gripper", {}, None)]
    assert SwitchablePilot(agent).resume(history, _view()) is True and agent.history == history
