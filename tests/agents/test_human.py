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


def _in_thread(fn, finished: threading.Event | None = None):
    """Run ``fn`` in a thread: ``(thread, out)``, ``out["v"]`` its result or exception; ``finished`` is set after."""
    out: dict = {}

    def target() -> None:
        out["v"] = _catch(fn)
        if finished is not None:
            finished.set()

    t = threading.Thread(target=target, daemon=True)
    t.start()
    return t, out


def _returned(thread: threading.Thread, out: dict):
    """What the pilot's act() returned (or raised) in ``thread``; the bound only guards a hang."""
    thread.join(30)
    assert not thread.is_alive(), "act() did not return"
    return out["v"]


def _catch(fn):
    try:
        return fn()
    except Exception as e:
        return e


def _until_waiting(channel: HumanChannel, guard_s: float = 30.0) -> None:
    """Return once the episode thread blocks for a person's call (``channel.waiting``); the bound only guards a hang.

    The channel publishes the view just before it starts waiting and offers no event for the wait itself, so
    this polls its public state.
    """
    end = time.monotonic() + guard_s
    while not channel.waiting:
        assert time.monotonic() < end, f"the pilot never waited for a person's call within {guard_s:.0f} s"
        time.sleep(0.001)


class WatchedCondition(threading.Condition):
    """A condition that says when a thread starts waiting on it: the observable moment a held agent is held."""

    def __init__(self) -> None:
        super().__init__()
        self.waiting = threading.Event()

    def wait(self, timeout: float | None = None) -> bool:
        self.waiting.set()  # still under the lock: whoever acts on this blocks until the wait below releases it
        return super().wait(timeout)


def _held(pilot: SwitchablePilot, view: PilotView):
    """Start ``pilot.act(view)`` in a thread and return ``(thread, out)`` once it is blocked in the shared control's
    wait; an act() that returns instead (it was not held) fails here."""
    event = pilot.control.cond.waiting
    t, out = _in_thread(lambda: pilot.act(view), finished=event)
    assert event.wait(30), "act() neither waited nor returned"
    assert "v" not in out, f"the pilot was not held: act() gave {out['v']!r}"
    return t, out


def _watched() -> Takeover:
    control = Takeover()
    control.cond = WatchedCondition()
    return control


def test_human_pilot_is_registered_and_waits_for_the_persons_call():
    """act() publishes the view as awaiting and returns the submitted call, marked as a person's turn."""
    pilot = make_pilot("human")
    seen = []
    pilot.channel.listeners.append(lambda v, awaiting: seen.append((v.turn, awaiting)))
    t, out = _in_thread(lambda: pilot.act(_view(3)))
    _until_waiting(pilot.channel)
    pilot.channel.submit(PilotAction("close_gripper", {}))
    v = _returned(t, out)
    assert v.name == "close_gripper" and v.usage["human_turns"] == 1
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
    _until_waiting(channel)
    pilot.close()
    v = _returned(t, out)
    assert isinstance(v, PilotError) and "episode ended" in str(v)


def test_agent_segment_is_held_while_paused_and_hands_over_when_taken_over():
    """A paused agent does not act; taking over ends its segment with a hand-over to the person."""
    agent = CountingAgent()
    pilot = SwitchablePilot(agent, control=_watched())
    pilot.reset("lift the block")
    assert pilot.act(_view(1)).name == "open_gripper" and agent.acted == 1
    pilot.pause()
    t, out = _held(pilot, _view(2))
    assert agent.acted == 1, "a paused agent does not act"
    pilot.take_over()
    v = _returned(t, out)
    assert isinstance(v, PilotHandover) and v.to == "human" and agent.acted == 1
    assert "took over from counting at turn 2" in str(v)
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
    _until_waiting(pilot.channel)
    pilot.channel.submit(PilotAction("close_gripper", {}))
    v = _returned(t, out)
    assert v.name == "close_gripper" and v.usage["human_turns"] == 1
    t, out = _in_thread(lambda: pilot.act(_view(5)))
    _until_waiting(pilot.channel)
    pilot.hand_back()
    v = _returned(t, out)
    assert isinstance(v, PilotHandover) and v.to == "counting" and agent.acted == 0
    assert pilot.name == "human" and pilot.describe() == {"name": "human", "took_over_from": {"name": "counting"}}


def test_closing_ends_a_paused_agent_and_owner_is_checked():
    """Stopping the episode while the agent is held ends its turn with the reason; a bad owner is refused."""
    agent = CountingAgent()
    pilot = SwitchablePilot(agent, control=_watched())
    pilot.pause()
    t, out = _held(pilot, _view(1))
    pilot.channel.close("stopped from the GUI")
    pilot.control.set()
    v = _returned(t, out)
    assert isinstance(v, PilotError) and "stopped from the GUI" in str(v) and agent.acted == 0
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
