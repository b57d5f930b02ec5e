"""A person as the pilot: each turn's view goes out to the Canvas-GUI and the person's call comes back.

:class:`HumanChannel` is where the episode loop (one thread, blocked in :meth:`HumanPilot.act`)
meets the GUI (another thread): ``publish`` hands out the view, ``submit`` hands in a call.
:class:`SwitchablePilot` wraps an agent pilot for "watch it live, pause between turns, take
over, hand back": every view is published to watchers, and while a person holds control the
person's calls are used instead of the agent's; an agent handed back to is reset first, so a
stateful one (the scripted expert) plans again from the state the person left. Turns a person decided carry
``usage["human_turns"] = 1``, so the episode totals say how many there were.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

from waa.agents.pilot import Pilot, PilotAction, PilotError, PilotView, register_pilot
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


class SwitchablePilot(Pilot):
    """An agent pilot a person can pause (between turns), take over from and hand back to.

    Args:
        agent: The pilot acting while nobody has taken over.
        channel: Where views are published and the person's calls arrive.
    """

    def __init__(self, agent: Pilot, channel: HumanChannel | None = None) -> None:
        self.agent = agent
        self.name = agent.name
        self.channel = channel or HumanChannel()
        self._cond = threading.Condition()
        self.paused = False
        self.human = False
        self._instruction = ""
        self._person_acted = False

    def describe(self) -> dict[str, Any]:
        return {**self.agent.describe(), "takeover": "human"}

    def reset(self, instruction: str) -> None:
        self._instruction = instruction
        self.agent.reset(instruction)

    def resume(self, history: list[tuple[str, dict[str, Any], Feedback]], view: PilotView) -> bool:
        """A branch continued by the agent: it catches up as it would on its own."""
        return self.agent.resume(history, view)

    def pause(self, paused: bool = True) -> None:
        """Hold the agent before its next turn (``False`` lets it go on)."""
        with self._cond:
            self.paused = paused
            self._cond.notify_all()

    def take_over(self) -> None:
        """From the next turn on (or the current one, if the agent is held), a person decides."""
        with self._cond:
            self.human = True
            self._cond.notify_all()

    def hand_back(self) -> None:
        """The agent decides again (a turn waiting for the person is handed to it)."""
        with self._cond:
            self.human, self.paused = False, False
            self._cond.notify_all()
        self.channel.release()

    def act(self, view: PilotView) -> PilotAction:
        while True:
            shown = self.human
            self.channel.publish(view, shown)
            with self._cond:
                while self.paused and not self.human:
                    self._cond.wait()
                human = self.human
            if not human:
                if self._person_acted:  # the agent's own plan is stale: it starts over from this state
                    self.agent.reset(self._instruction)
                    self._person_acted = False
                return self.agent.act(view)
            if not shown:  # taken over while held: now the view wants the person's call
                self.channel.publish(view, True)
            action = self.channel.wait_call()
            if action is not None:
                self._person_acted = True
                return _mark_human(action)

    def close(self) -> None:
        self.channel.close("the episode ended")
        self.agent.close()
