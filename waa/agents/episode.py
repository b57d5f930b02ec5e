"""One episode: world + harness + pilot, turn by turn, into a trace.

Each turn the harness composes the Canvas, the pilot picks one call, the harness runs
it, and the turn (what the pilot saw, what it did, the feedback, the simulator state
it saw) is appended to the trace before the next turn starts. The benchmark's own
check decides success; the episode ends on success, on ``finish_task``, when a budget
is used up, or when the pilot fails (recorded with the reason).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from waa.agents.pilot import Pilot, PilotError, PilotView
from waa.harness import Harness, HarnessConfig
from waa.models.errors import ModelError
from waa.traces import EpisodeInfo, EpisodeWriter, write_report
from waa.world import make_world
from waa.world.errors import SimulatorError


@dataclass
class EpisodeResult:
    """Outcome of one episode (success is the benchmark's check)."""

    task: str
    init_index: int
    success: bool
    turns: int
    physical_ops: int
    wall_s: float
    terminated_by: str
    failure_reason: str | None
    folder: Path
    agent_verdict: bool | None = None
    usage: dict[str, Any] = field(default_factory=dict)


TurnCallback = Callable[[int, str, str, bool], None]


def _short(text: str, n: int = 90) -> str:
    text = " ".join(text.split())
    return text if len(text) <= n else text[: n - 1] + "…"


def print_turn(turn: int, tool: str, message: str, ok: bool) -> None:
    print(f"  turn {turn:2d}  {tool:<16} {'ok ' if ok else 'ERR'} {_short(message)}", flush=True)


def run_episode(
    task: str,
    init_index: int,
    pilot: Pilot,
    out: str | Path,
    config: HarnessConfig | None = None,
    on_turn: TurnCallback | None = print_turn,
    overwrite: bool = False,
) -> EpisodeResult:
    """Run one episode and write its trace and HTML report into ``out``."""
    config = config or HarnessConfig()
    t0 = time.monotonic()
    world = make_world(task, init_index)
    harness = Harness(world, config)
    info = EpisodeInfo(
        task=task,
        init_index=init_index,
        instruction=world.instruction,
        pilot=pilot.describe(),
        config={"source": config.source, "grounding": config.grounding, "profile": config.profile},
        tools=harness.registry.openai_tools(),
    )
    writer = EpisodeWriter(Path(out), info, overwrite=overwrite)
    for role, name, privileged in harness.backends():
        writer.note_backend(role, name, privileged=privileged)
    terminated_by, failure = "budget", None
    usage: dict[str, float] = {}
    try:
        pilot.reset(world.instruction)
        feedback = None
        while True:
            reason = harness.control.budget_exhausted()
            if reason:
                failure = reason
                break
            t_obs = time.monotonic()
            state = world.get_state()
            canvas = harness.build_canvas()
            view = PilotView(
                turn=harness.control.turns + 1,
                instruction=world.instruction,
                context=harness.context_text(),
                canvas=canvas,
                profile=harness.profile,
                coordinate_text=harness.coordinate_text(),
                tools=harness.registry.openai_tools(),
                feedback=feedback,
            )
            seen_context = harness.control.snapshot()
            t_pilot = time.monotonic()
            try:
                action = pilot.act(view)
            except (PilotError, ModelError) as e:
                terminated_by, failure = "pilot_error", str(e)
                break
            t_tool = time.monotonic()
            call, feedback = harness.call(action.name, action.arguments)
            t_end = time.monotonic()
            for k, v in action.usage.items():
                if isinstance(v, int | float):
                    usage[k] = usage.get(k, 0) + v
            writer.record_turn(
                prompt=view.context,
                call=call,
                feedback=feedback,
                canvas=canvas.image,
                state=state,
                context=seen_context,
                pilot_output=action.text,
                timing={
                    "observe_s": t_pilot - t_obs,
                    "pilot_s": t_tool - t_pilot,
                    "tool_s": t_end - t_tool,
                    **{f"canvas_{k}_s": v for k, v in harness.workspace.timings.items()},
                },
                usage=action.usage,
            )
            if on_turn is not None:
                on_turn(view.turn, call.name, feedback.message, feedback.ok)
            if world.success():
                terminated_by, failure = "success", None
                break
            if harness.finished:
                terminated_by = "finish_task"
                failure = None if world.success() else "the pilot ended the episode before the goal was reached"
                break
    except SimulatorError as e:
        terminated_by, failure = "simulator_error", str(e)
    finally:
        success = False
        try:
            success = bool(world.success())
        except Exception:  # a crashed simulator has no verdict: the episode failed
            pass
        if not success and failure is None:
            failure = "goal not reached"
        writer.finish(
            success=success,
            failure_reason=None if success else failure,
            agent_success=harness.agent_verdict,
            terminated_by=terminated_by,
            privileged_uses=sorted(world.privileged_uses),
        )
        writer.close()
        write_report(Path(out))
        privileged_uses = sorted(world.privileged_uses)
        harness.close()
        world.close()
        pilot.close()
    return EpisodeResult(
        task=task,
        init_index=init_index,
        success=success,
        turns=harness.control.turns,
        physical_ops=harness.control.physical_ops,
        wall_s=time.monotonic() - t0,
        terminated_by=terminated_by,
        failure_reason=None if success else failure,
        folder=Path(out),
        agent_verdict=harness.agent_verdict,
        usage={**usage, "privileged_uses": privileged_uses},
    )
