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
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from waa.agents.human import HumanChannel, HumanPilot, SwitchablePilot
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
        self.thread: threading.Thread | None = None
        self.out: Path | None = None
        self.result: Any | None = None
        self.error: str | None = None
        self.view: PilotView | None = None
        self._seq = 0
        self._sent: dict[int, float] = {}
        #: ``(seq, ms)``: publish -> decoded in a page, per acknowledged frame.
        self.latencies: list[tuple[int, float]] = []

    # ------------------------------------------------------------------ episodes
    @property
    def running(self) -> bool:
        return self.thread is not None and self.thread.is_alive()

    def start(self, pilot: str = "human", task: str | None = None, init: int | None = None, **options: Any) -> Path:
        """Start a live episode with a person (``human``) or an agent pilot the person may take over from."""
        task, init = task or self.config.task, self.config.init if init is None else int(init)
        stamp = time.strftime("%Y%m%d-%H%M%S", time.gmtime())
        out = Path(self.config.out_root) / task.replace("/", "_") / f"init_{init}" / f"{stamp}-{pilot}"

        base = self.base_harness
        grounding = self.config.grounding if pilot == "human" else takeover_grounding(base.grounding)
        harness = replace(base, grounding=grounding)

        def runner(p: Pilot, on_turn: Any) -> Any:
            from waa.episode import EpisodeConfig, PilotConfig, run_episode

            pc = PilotConfig(type=pilot, options=dict(options))
            config = EpisodeConfig(task=task, init=init, out=str(out), pilot=pc, harness=harness)
            return run_episode(config, p, on_turn, overwrite=True)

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
        self.channel = HumanChannel()
        self.channel.listeners.append(self._on_view)
        self.pilot = (
            HumanPilot(self.channel)
            if pilot == "human"
            else SwitchablePilot(make_pilot(pilot, **options), self.channel)
        )
        self.out, self.result, self.error, self.view = out, None, None, None
        self.harness = harness
        self.thread = threading.Thread(target=self._run, args=(runner, self.pilot, out), name="waa-gui-episode")
        self.thread.daemon = True
        self.thread.start()
        self.hub.broadcast({"type": "episode_start", "pilot": pilot, "out": str(out), **info})
        return out

    def _run(self, runner: Any, pilot: Pilot, out: Path) -> None:
        try:
            self.result = r = runner(pilot, self._on_turn)
            end = {"success": r.success, "turns": r.turns, "terminated_by": r.terminated_by, "reason": r.failure_reason}
        except Exception as e:  # a world that cannot be built, a branch that cannot start: the page shows why
            self.error = f"{type(e).__name__}: {e}"
            end = {"success": False, "turns": 0, "terminated_by": "error", "reason": self.error}
        self.hub.broadcast({"type": "episode_end", "out": str(out), **end})

    def stop(self, timeout: float = 30.0) -> None:
        """End the live episode (a waiting person's turn ends it at once; an agent's after its turn)."""
        self.channel.close("stopped from the GUI")
        if self.thread is not None:
            self.thread.join(timeout)

    def wait(self, timeout: float | None = None) -> Any:
        """Block until the live episode has ended; its result."""
        if self.thread is not None:
            self.thread.join(timeout)
        return self.result

    # ------------------------------------------------------------------ views out
    def _on_view(self, view: PilotView, awaiting: bool) -> None:
        self._seq += 1
        self.view = view
        msg = view_message(view, self._seq, awaiting)
        msg["paused"] = bool(getattr(self.pilot, "paused", False))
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

    def _switchable(self) -> SwitchablePilot:
        if not isinstance(self.pilot, SwitchablePilot):
            raise GuiError("pause, take over and hand back apply to an agent episode: start one with an agent pilot")
        return self.pilot

    def control(self, action: str) -> None:
        """``pause`` / ``resume`` the agent between turns, ``take_over`` from it, ``hand_back`` to it."""
        p = self._switchable()
        if action == "pause":
            p.pause(True)
        elif action == "resume":
            p.pause(False)
        elif action == "take_over":
            p.take_over()
        elif action == "hand_back":
            p.hand_back()
        else:
            raise GuiError(f"unknown control {action!r}: pause, resume, take_over or hand_back")
        self.hub.broadcast({"type": "pilot_state", "paused": p.paused, "human": p.human})

    def state(self) -> dict[str, Any]:
        """A summary for ``/api/state`` and tests."""
        p = self.pilot
        return {
            "running": self.running,
            "out": None if self.out is None else str(self.out),
            "turn": None if self.view is None else self.view.turn,
            "awaiting": self.channel.waiting,
            "tcp": None
            if self.view is None or self.view.canvas.tcp is None
            else list(map(float, self.view.canvas.tcp)),
            "pilot": None if p is None else p.name,
            "paused": bool(getattr(p, "paused", False)),
            "human": isinstance(p, HumanPilot) or bool(getattr(p, "human", False)),
            "error": self.error,
        }
