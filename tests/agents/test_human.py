"""The human pilot and the switchable wrapper: a person's call in, pause, take over, hand back."""

from __future__ import annotations

import threading
import time

import pytest

from tests.gui.synthetic import canvas
from waa.agents.human import HumanChannel, HumanPilot, SwitchablePilot
from waa.agents.pilot import Pilot, PilotAction, PilotError, PilotView, make_pilot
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


def test_switchable_pilot_pauses_takes_over_and_hands_back():
    """Held while paused; the person's call while taken over; on hand-back the agent is reset and acts."""
    agent = CountingAgent()
    pilot = SwitchablePilot(agent)
    pilot.reset("lift the block")
    assert pilot.act(_view(1)).name == "open_gripper" and agent.acted == 1
    pilot.pause()
    t, out = _in_thread(lambda: pilot.act(_view(2)))
    time.sleep(0.05)
    assert t.is_alive() and agent.acted == 1, "a paused agent does not act"
    pilot.take_over()
    _until(lambda: pilot.channel.waiting)
    pilot.channel.submit(PilotAction("close_gripper", {}))
    t.join(5)
    assert out["v"].name == "close_gripper" and out["v"].usage["human_turns"] == 1 and agent.acted == 1
    t, out = _in_thread(lambda: pilot.act(_view(3)))
    _until(lambda: pilot.channel.waiting)
    pilot.hand_back()
    t.join(5)
    assert out["v"].name == "open_gripper" and agent.acted == 2 and agent.resets == 2
    assert pilot.describe()["takeover"] == "human"


def test_switchable_pilot_lets_the_agent_catch_up_on_a_branch():
    """resume() is the agent's: a branch handed to it continues its own recorded plan."""

    class Resuming(CountingAgent):
        def resume(self, history, view):
            self.history = history
            return True

    agent = Resuming()
    history = [("open_gripper", {}, None)]
    assert SwitchablePilot(agent).resume(history, _view()) is True and agent.history == history
