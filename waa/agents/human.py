"""A person as the pilot: each turn's view goes out to the Canvas-GUI and the person's call comes back.

:class:`HumanChannel` is where the episode loop (one thread, blocked in :meth:`HumanPilot.act`)
meets the GUI (another thread): ``publish`` hands out the view, ``submit`` hands in a call.
:class:`SwitchablePilot` wraps an agent pilot for "watch it live, pause between turns, take
over, hand back": every view is published to watchers; taking over or handing back ends the
current trace at that turn (:class:`~waa.agents.pilot.PilotHandover`) and the GUI continues it
as a branch with the other pilot, so every trace has one pilot and names its parent and turn.
Turns a person decided carry ``usage["human_turns"] = 1``, so the episode totals say how many
there were.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

from waa.agents.pilot import Pilot, PilotAction, PilotError, PilotHandover, PilotView, register_pilot
from waa.tools import Feedback

ViewListener = Callable[[PilotView, bool], None]


class HumanChannel:
    """The latest view out, one call in (thread-safe).

    Listeners get ``(view, awaiting)`` on every publish: ``awaiting`` says a person's call is
    wanted for it (a human turn) rather than the view only being shown (an agent turn).
    """

    def __init__(self) -> None:
        self._cond = threading.Condition()
        self._call: PilotAction | None = None
        self._waiting = False
        self._closed: str | None = None
        self._released = False
        self.view: PilotView | None = None
        self.listeners: list[ViewListener] = []

    @property
    def closed(self) -> str | None:
        """Why the channel was closed (``None`` while open)."""
        return self._closed

    @property
    def waiting(self) -> bool:
        """Whether the episode is blocked until a person sends a call."""
        return self._waiting

    def publish(self, view: PilotView, awaiting: bool) -> None:
        self.view = view
        for fn in list(self.listeners):
            fn(view, awaiting)

    def submit(self, action: PilotAction) -> None:
        """Hand in the person's call for the current turn.

        Raises:
            PilotError: When no turn is waiting for a call.
        """
        with self._cond:
            if not self._waiting or self._call is not None:
                raise PilotError("no turn is waiting for a call (the episode is busy or an agent holds control)")
            self._call = action
            self._cond.notify_all()

    def wait_call(self) -> PilotAction | None:
        """Block until a call is submitted (``None`` when :meth:`release` hands the turn back)."""
        with self._cond:
            self._waiting, self._released = True, False
            try:
                while self._call is None and self._closed is None and not self._released:
                    self._cond.wait()
                if self._closed is not None:
                    raise PilotError(self._closed)
                action, self._call = self._call, None
                return action
            finally:
                self._waiting = False

    def release(self) -> None:
        """Let a waiting turn go without a call (the person hands control back)."""
        with self._cond:
            self._released = True
            self._cond.notify_all()

    def close(self, reason: str) -> None:
        """End every wait: the waiting pilot raises :class:`PilotError` with ``reason``."""
        with self._cond:
            self._closed = reason
            self._cond.notify_all()


def _mark_human(action: PilotAction) -> PilotAction:
    action.usage = {**action.usage, "human_turns": 1}
    return action


@register_pilot("human")
class HumanPilot(Pilot):
    """Publishes each view to a :class:`HumanChannel` and waits for the person's call.

    Args:
        channel: Shared with the GUI; a new one when omitted.
    """

    def __init__(self, channel: HumanChannel | None = None) -> None:
        self.channel = channel or HumanChannel()

    def act(self, view: PilotView) -> PilotAction:
        if not self.channel.listeners:
            raise PilotError("the human pilot needs a person at the Canvas-GUI: run `waa gui TASK` instead")
        while True:
            self.channel.publish(view, True)
            action = self.channel.wait_call()
            if action is not None:
                return _mark_human(action)

    def close(self) -> None:
        self.channel.close("the episode ended")


class Takeover:
    """Who pilots a GUI episode chain, shared by its segments: the agent (paused or not) or a person.

    It outlives each segment's pilot, so a control pressed while one segment hands over to the
    next is not lost.
    """

    def __init__(self) -> None:
        self.cond = threading.Condition()
        self.paused = False
        self.human = False

    def set(self, *, paused: bool | None = None, human: bool | None = None) -> None:
        with self.cond:
            if paused is not None:
                self.paused = paused
            if human is not None:
                self.human = human
            self.cond.notify_all()


class SwitchablePilot(Pilot):
    """One segment of a GUI episode chain: the agent's, or a person's who took over from it.

    The agent's segment publishes each view to watchers and may be held between turns; once a
    person takes over, its next turn raises :class:`~waa.agents.pilot.PilotHandover` instead of
    deciding, so the episode ends there and the person continues in a new trace branched at that
    turn. A person's segment hands back the same way. Each trace thus has one pilot, and names
    the trace and turn it continues.

    Args:
        agent: The agent pilot (acting in its own segment; named in a person's segment).
        channel: Where views are published and the person's calls arrive.
        control: The chain's shared state (a new one when omitted).
        owner: ``agent`` or ``human``: whose segment this is.
    """

    def __init__(
        self, agent: Pilot, channel: HumanChannel | None = None, control: Takeover | None = None, owner: str = "agent"
    ) -> None:
        if owner not in ("agent", "human"):
            raise ValueError(f"owner must be 'agent' or 'human', got {owner!r}")
        self.agent = agent
        self.owner = owner
        self.name = agent.name if owner == "agent" else "human"
        self.channel = channel or HumanChannel()
        self.control = control or Takeover()

    @property
    def paused(self) -> bool:
        return self.control.paused

    @property
    def human(self) -> bool:
        return self.control.human

    def describe(self) -> dict[str, Any]:
        if self.owner == "human":
            return {"name": "human", "took_over_from": self.agent.describe()}
        return {**self.agent.describe(), "takeover": "human"}

    def reset(self, instruction: str) -> None:
        if self.owner == "agent":
            self.agent.reset(instruction)

    def resume(self, history: list[tuple[str, dict[str, Any], Feedback]], view: PilotView) -> bool:
        """A branch continued by the agent: it catches up as it would on its own."""
        return self.agent.resume(history, view) if self.owner == "agent" else False

    def pause(self, paused: bool = True) -> None:
        """Hold the agent before its next turn (``False`` lets it go on)."""
        self.control.set(paused=paused)

    def take_over(self) -> None:
        """From the agent's next turn on (or the current one, if it is held), a person decides."""
        self.control.set(human=True)

    def hand_back(self) -> None:
        """The agent decides again (a turn waiting for the person is handed to it)."""
        self.control.set(human=False, paused=False)
        self.channel.release()

    def act(self, view: PilotView) -> PilotAction:
        c = self.control
        if self.owner == "agent":
            self.channel.publish(view, False)
            with c.cond:
                while c.paused and not c.human and self.channel.closed is None:
                    c.cond.wait()
                human = c.human
            if self.channel.closed is not None:
                raise PilotError(self.channel.closed)
            if human:
                raise PilotHandover("human", f"a person took over from {self.agent.name} at turn {view.turn}")
            return self.agent.act(view)
        while True:
            if not c.human:
                raise PilotHandover(self.agent.name, f"the person handed back to {self.agent.name} at turn {view.turn}")
            self.channel.publish(view, True)
            action = self.channel.wait_call()
            if action is not None:
                return _mark_human(action)

    def close(self) -> None:
        self.channel.close("the episode ended")
        self.agent.close()
