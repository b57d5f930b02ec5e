"""One GUI session: the episode running behind the page, and what the page may ask of it.

The episode runs in its own thread through the ordinary episode loop, with a
:class:`~waa.agents.human.HumanPilot` (a person pilots) or a
:class:`~waa.agents.human.SwitchablePilot` around an agent (watch, pause, take over, hand
back). Its trace is written like any other. Every published view is fanned out to the pages;
the controlling page's calls go back through the :class:`~waa.agents.human.HumanChannel`.
"""

from __future__ import annotations

import struct
import threading
import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from waa.agents.human import HumanChannel, HumanPilot, SwitchablePilot, Takeover
from waa.agents.pilot import Pilot, PilotAction, PilotError, PilotView, make_pilot
from waa.gui.errors import GuiError
from waa.gui.frames import canvas_frame, view_message
from waa.gui.hub import Hub
from waa.gui.preview import preview_drag
from waa.harness import HarnessConfig


@dataclass(frozen=True)
class GuiConfig:
    """What ``waa gui`` serves.

    Attributes:
        task: Registry task of the live episode.
        init: Its init-state index.
        out_root: Folder under which each GUI episode gets its own trace folder.
        runs_root: Folder whose recorded episodes the page may open (nothing outside it).
        grounding: Grounding backend of GUI episodes (``human``: clicks and boxes, not privileged).
    """

    task: str = "robosuite/lift"
    init: int = 0
    out_root: str = "runs/gui"
    runs_root: str = "runs"
    grounding: str = "human"

    def __post_init__(self) -> None:
        if self.init < 0:
            raise ValueError(f"init must be >= 0, got {self.init}")
        if not self.task.strip():
            raise ValueError("task must name a registered task (see `waa tasks`)")


def _stamp() -> str:
    return time.strftime("%Y%m%d-%H%M%S", time.gmtime())


@dataclass
class _Segment:
    """One trace of a GUI episode chain: its pilot, folder, how it runs, and what the pages are told."""

    pilot: Pilot
    out: Path
    runner: Any
    harness: HarnessConfig
    info: dict[str, Any] = field(default_factory=dict)


def takeover_grounding(name: str) -> str:
    """The grounding of an agent episode a person may take over: ``sim`` also lifts the person's gestures."""
    return "human+sim" if name == "sim" else name


def frame_bytes(seq: int, image: bytes) -> bytes:
    """The binary message of a Canvas: its ``seq`` (4 bytes, big-endian) then the image."""
    return struct.pack(">I", seq) + image


class GuiSession:
    """The live episode and its controls (see the module docstring).

    Args:
        config: Task, folders and grounding.
        harness: Harness settings. A person's episode grounds with ``config.grounding``; an agent's
            keeps the harness's own backend (``sim`` becomes ``human+sim``, so clicks work on take-over).
    """

    def __init__(self, config: GuiConfig | None = None, harness: HarnessConfig | None = None) -> None:
        self.config = config or GuiConfig()
        self.base_harness = harness or HarnessConfig()
        self.harness = replace(self.base_harness, grounding=self.config.grounding)
        self.hub = Hub()
        self.channel = HumanChannel()
        self.channel.listeners.append(self._on_view)
        self.pilot: Pilot | None = None
        self.takeover = Takeover()
        #: The chain's agent ``(name, options, grounding)``; ``None`` when a person started alone.
        self.agent: tuple[str, dict[str, Any], str] | None = None
        self._stopping = False
        self.task, self.init = self.config.task, self.config.init
        self.thread: threading.Thread | None = None
        self.out: Path | None = None
        self.result: Any | None = None
        self.error: str | None = None
        self.view: PilotView | None = None
        self._seq = 0
        self._sent: dict[int, float] = {}
        #: ``(seq, ms)``: publish -> decoded in a page, per acknowledged frame.
        self.latencies: list[tuple[int, float]] = []

    @property
    def running(self) -> bool:
        return self.thread is not None and self.thread.is_alive()

    def check_start(self, pilot: str = "human", task: str | None = None, init: int | None = None) -> tuple[str, int]:
        """The task and init a start would use, after checking them and the pilot's name (nothing is stopped).

        Raises:
            GuiError: For an unknown task or pilot, or a negative init.
        """
        from waa.agents.pilot import pilot_names
        from waa.world.errors import WorldError
        from waa.world.registry import get_task

        task, init = task or self.config.task, self.config.init if init is None else int(init)
        try:
            get_task(task)
        except WorldError as e:
            raise GuiError(str(e)) from None
        if init < 0:
            raise GuiError(f"init must be >= 0, got {init}")
        if pilot not in pilot_names():
            raise GuiError(f"unknown pilot {pilot!r}: one of {', '.join(pilot_names())}")
        return task, init

    def start(self, pilot: str = "human", task: str | None = None, init: int | None = None, **options: Any) -> Path:
        """Start a live episode with a person (``human``) or an agent pilot the person may take over from."""
        task, init = self.check_start(pilot, task, init)
        out = Path(self.config.out_root) / task.replace("/", "_") / f"init_{init}" / f"{_stamp()}-{pilot}"

        base = self.base_harness
        grounding = self.config.grounding if pilot == "human" else takeover_grounding(base.grounding)
        harness = replace(base, grounding=grounding)

        def runner(p: Pilot, on_turn: Any) -> Any:
            from waa.episode import EpisodeConfig, PilotConfig, run_episode

            pc = PilotConfig(type=pilot, options=dict(options))
            config = EpisodeConfig(task=task, init=init, out=str(out), pilot=pc, harness=harness)
            return run_episode(config, p, on_turn, overwrite=True)

        self.task, self.init = task, init
        return self.launch(pilot, options, out, runner, {"task": task, "init": init}, harness)

    def launch(
        self, pilot: str, options: dict[str, Any], out: Path, runner: Any, info: dict[str, Any], harness: HarnessConfig
    ) -> Path:
        """Run ``runner(pilot, on_turn)`` (an episode loop writing into ``out``) in the episode thread.

        Args:
            pilot: ``human`` or an agent pilot's registry name (wrapped so a person can take over).
            options: The agent pilot's keyword options.
            out: The new trace folder.
            runner: Runs the episode with the given pilot and turn callback; answers its result.
            info: Shown to the pages with ``episode_start``.
            harness: The episode's harness settings (drag previews use its bounds).
        """
        if self.running:
            raise GuiError("an episode is running: stop it first")
        self.takeover, self._stopping = Takeover(), False
        self.agent = None if pilot == "human" else (pilot, dict(options), harness.grounding)
        first = HumanPilot(self._new_channel()) if pilot == "human" else self._segment_pilot("agent")
        seg = _Segment(first, out, runner, harness, info)
        self.thread = threading.Thread(target=self._run, args=(seg,), name="waa-gui-episode", daemon=True)
        self._begin(seg)
        self.thread.start()
        return out

    def _new_channel(self) -> HumanChannel:
        self.channel = HumanChannel()
        self.channel.listeners.append(self._on_view)
        return self.channel

    def _segment_pilot(self, owner: str) -> SwitchablePilot:
        """A fresh agent (so it plans again from the state it is handed) wrapped for one segment."""
        assert self.agent is not None
        name, options, _ = self.agent
        return SwitchablePilot(make_pilot(name, **options), self._new_channel(), self.takeover, owner)

    def _begin(self, seg: _Segment) -> None:
        self.pilot, self.out, self.harness = seg.pilot, seg.out, seg.harness
        self.result, self.error, self.view = None, None, None
        self.hub.broadcast({"type": "episode_start", "pilot": seg.pilot.name, "out": str(seg.out), **seg.info})

    def _run(self, seg: _Segment | None) -> None:
        while seg is not None:
            nxt = None
            try:
                self.result = r = seg.runner(seg.pilot, self._on_turn)
                end = {
                    "success": r.success,
                    "turns": r.turns,
                    "terminated_by": r.terminated_by,
                    "reason": r.failure_reason,
                }
                if r.terminated_by == "handed_over" and not self._stopping:
                    nxt = self._continuation(r)
                    end["continued_in"] = str(nxt.out)
            except Exception as e:  # a world that cannot be built, a branch that cannot start: the page shows why
                self.error = f"{type(e).__name__}: {e}"
                end = {"success": False, "turns": 0, "terminated_by": "error", "reason": self.error}
            self.hub.broadcast({"type": "episode_end", "out": str(seg.out), **end})
            if nxt is not None:
                self._begin(nxt)
            seg = nxt

    def _continuation(self, parent: Any) -> _Segment:
        """The branch that goes on where ``parent`` handed over: a person's, or the agent's again."""
        from waa.episode import branch_episode

        assert self.agent is not None
        name, options, agent_grounding = self.agent
        human = self.takeover.human
        pilot = self._segment_pilot("human" if human else "agent")
        turn = parent.turns + 1
        out = Path(self.config.out_root) / "branches" / f"{parent.folder.name}-turn{turn}-{_stamp()}-{pilot.name}"
        grounding = self.config.grounding if human else agent_grounding
        overrides = {
            "out": str(out),
            "pilot.type": "human" if human else name,
            "pilot.options": {} if human else dict(options),
            "harness.grounding": grounding,
        }

        def runner(p: Pilot, on_turn: Any) -> Any:
            return branch_episode(parent.folder, turn, overrides, pilot=p, on_turn=on_turn)

        info = {"parent": str(parent.folder), "turn": turn, "handover": True}
        return _Segment(pilot, out, runner, replace(self.harness, grounding=grounding), info)

    def stop(self, timeout: float = 30.0) -> None:
        """End the live episode (a waiting person's turn ends it at once; an agent's after its turn)."""
        self._stopping = True
        self.channel.close("stopped from the GUI")
        self.takeover.set()  # wakes an agent held by pause, which then sees the closed channel
        if self.thread is not None:
            self.thread.join(timeout)

    def wait(self, timeout: float | None = None) -> Any:
        """Block until the live episode (and any continuation it was handed to) has ended; its result."""
        if self.thread is not None:
            self.thread.join(timeout)
        return self.result

    # ------------------------------------------------------------------ views out
    def _on_view(self, view: PilotView, awaiting: bool) -> None:
        self._seq += 1
        self.view = view
        msg = view_message(view, self._seq, awaiting)
        msg["paused"] = self.takeover.paused
        frame = frame_bytes(self._seq, canvas_frame(view))
        self._sent[self._seq] = msg["t_pub"]
        self.hub.latest = (msg, frame)
        self.hub.broadcast(msg, frame)

    def _on_turn(self, turn: int, tool: str, message: str, ok: bool) -> None:
        self.hub.broadcast({"type": "turn", "turn": turn, "tool": tool, "message": message, "ok": ok})

    def frame_ack(self, seq: int, t_client: float) -> float | None:
        """A page decoded frame ``seq`` at Unix time ``t_client`` (s): the publish -> browser latency (ms)."""
        t = self._sent.get(int(seq))
        if t is None:
            return None
        ms = (float(t_client) - t) * 1000.0
        self.latencies.append((int(seq), ms))
        return ms

    # ------------------------------------------------------------------ calls in
    def submit(self, name: str, arguments: Any, text: str = "") -> None:
        """The person's tool call for the waiting turn.

        Raises:
            GuiError: When no turn waits for a person's call.
        """
        if not isinstance(name, str) or not name:
            raise GuiError("a call needs a tool name")
        try:
            self.channel.submit(PilotAction(name, arguments if arguments is not None else {}, text=text))
        except PilotError as e:
            raise GuiError(str(e)) from None

    def preview(self, start: list[float], end: list[float], axis: str = "auto", from_tcp: bool = True) -> dict:
        """Convert a drag on the current Canvas without moving anything (see :func:`preview_drag`)."""
        if self.view is None:
            raise GuiError("no Canvas yet")
        return preview_drag(self.view, start, end, axis, from_tcp, self.harness.workspace.drag)

    def control(self, action: str) -> None:
        """``pause`` / ``resume`` the agent between turns, ``take_over`` from it, ``hand_back`` to it.

        Taking over ends the agent's trace at its next turn and continues in a person's branch;
        handing back ends the person's and continues in the agent's (see :class:`SwitchablePilot`).
        """
        p = self.pilot
        if self.agent is None or not isinstance(p, SwitchablePilot):
            raise GuiError("pause, take over and hand back apply to an agent episode: start one with an agent pilot")
        controls = {
            "pause": lambda: p.pause(True),
            "resume": lambda: p.pause(False),
            "take_over": p.take_over,
            "hand_back": p.hand_back,
        }
        if action not in controls:
            raise GuiError(f"unknown control {action!r}: pause, resume, take_over or hand_back")
        controls[action]()  # the chain's shared state: a switch under way passes it on
        self.hub.broadcast({"type": "pilot_state", "paused": p.paused, "human": p.human})

    def state(self) -> dict[str, Any]:
        """A summary for ``/api/state`` and tests."""
        p = self.pilot
        return {
            "running": self.running,
            "task": self.task,
            "init": self.init,
            "out": None if self.out is None else str(self.out),
            "turn": None if self.view is None else self.view.turn,
            "awaiting": self.channel.waiting,
            "tcp": None
            if self.view is None or self.view.canvas.tcp is None
            else list(map(float, self.view.canvas.tcp)),
            "pilot": None if p is None else p.name,
            "paused": self.takeover.paused,
            "human": isinstance(p, HumanPilot) or self.takeover.human,
            "error": self.error,
        }
