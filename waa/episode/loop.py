"""One episode: world + harness + pilot, turn by turn, into a trace.

Each turn the harness composes the Canvas, the pilot picks one call, the harness runs it,
and the turn is appended to the trace before the next one starts: what the pilot was given
(the main-agent request exactly as sent, or as a model would have been sent it), every model
call made within the turn (main and sub-agents), the call, the feedback, and the simulator
and session state it started from (so any turn can be branched). The benchmark's own check
decides success. Whatever ends the episode — success, ``finish_task``, a budget, a pilot or
endpoint failure, a hand-over to another pilot, a crashed simulator, a bug — is recorded as
``terminated_by`` with the reason; nothing escapes as a traceback (except under
``WAA_STRICT=1``, which tests set, where an internal error is re-raised after the trace is
closed).
"""

from __future__ import annotations

import os
import time
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from waa.agents.main_prompt import build_messages
from waa.agents.pilot import Pilot, PilotError, PilotHandover, PilotView
from waa.config_codec import ConfigError
from waa.episode.build import build_harness, build_pilot, pin_skills
from waa.episode.config import EpisodeConfig
from waa.episode.steps import start_recording
from waa.harness.snapshot import SessionState, restore_session, save_session
from waa.models.client import image_part
from waa.models.config import ModelConfig
from waa.models.errors import ModelError
from waa.models.transcript import IMAGE_SCHEME, Transcript, numeric_counters, split_images
from waa.tools import Feedback
from waa.traces import EpisodeInfo, EpisodeWriter, write_report
from waa.world import make_world
from waa.world.errors import SimulatorError, WorldError
from waa.world.gl_context import release_current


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
    usage_by_role: dict[str, dict[str, float]] = field(default_factory=dict)
    skills: dict[str, Any] | None = None


@dataclass
class Restart:
    """Where a branch starts: the parent's state at the start of turn ``turn``.

    Attributes:
        run_dir: The parent episode folder.
        turn: The parent turn the branch replaces (its state is restored, its call is not replayed).
        state: ``World.get_state()`` recorded at the start of that turn.
        session: The harness session of that turn, decoded (``None`` for traces without one).
        memory: ``(tool, arguments, feedback)`` of every parent turn before ``turn``, replayed
            into the control context.
    """

    run_dir: str
    turn: int
    state: dict[str, Any]
    session: SessionState | None
    memory: list[tuple[str, dict[str, Any], Feedback]]

    def memory_record(self) -> list[dict[str, Any]]:
        """The inherited memory as JSON, for the branch's own folder (``states/inherited.json``)."""
        return [{"name": t, "arguments": a, "feedback": fb.to_record()} for t, a, fb in self.memory]


TurnCallback = Callable[[int, str, str, bool], None]

#: How the request a model would have been sent is encoded for non-model pilots: lossless, full size.
_RENDERED = ModelConfig(model="rendered", image_format="png")


class _Stop(Exception):
    def __init__(self, terminated_by: str, reason: str, detail: str | None = None) -> None:
        super().__init__(reason)
        self.terminated_by, self.reason, self.detail = terminated_by, reason, detail


def _short(text: str, n: int = 90) -> str:
    text = " ".join(text.split())
    return text if len(text) <= n else text[: n - 1] + "…"


def print_turn(turn: int, tool: str, message: str, ok: bool) -> None:
    print(f"  turn {turn:2d}  {tool:<16} {'ok ' if ok else 'ERR'} {_short(message)}", flush=True)


def _strict() -> bool:
    return os.environ.get("WAA_STRICT", "") not in ("", "0")


def _usage_totals(by_role: dict[str, dict[str, float]]) -> dict[str, float]:
    out: dict[str, float] = {}
    for role in by_role.values():
        for k in ("model_calls", "attempts", "input_tokens", "output_tokens", "latency_s", "cost_usd"):
            if k in role:
                out[k] = out.get(k, 0) + role[k]
    return out


def run_episode(
    config: EpisodeConfig,
    pilot: Pilot | None = None,
    on_turn: TurnCallback | None = print_turn,
    overwrite: bool = False,
    restart: Restart | None = None,
) -> EpisodeResult:
    """Run one episode into ``config.folder`` (trace + HTML report).

    Args:
        config: The whole episode; written into ``episode.json``.
        pilot: A pre-built pilot (the GUI's person, a test's bridge); built from ``config`` when ``None``.
        on_turn: Called after every turn with (turn, tool, feedback message, ok).
        overwrite: Replace an episode already in the folder.
        restart: Continue from a recorded turn instead of the task's init state (see :mod:`waa.episode.branch`).

    Raises:
        ConfigError: When the config cannot run (checked before anything is built).
    """
    config.check_runnable()
    config = pin_skills(config)  # a broken or changed library stops here; episode.json names the one used
    t0 = time.monotonic()
    pilot = pilot or build_pilot(config)
    out = Path(config.folder)
    world = make_world(config.task, config.init)
    harness, subs = None, None
    writer = steps = None
    terminated_by, failure, crash = "budget", None, None
    by_role: dict[str, dict[str, float]] = {}
    try:
        harness, subs = build_harness(config, world)
        if restart is not None:  # before the writer: a state that does not fit writes no episode
            _restore(world, harness, restart)
        info = EpisodeInfo(
            task=config.task,
            init_index=config.init,
            instruction=world.instruction,
            pilot={**pilot.describe(), "sub_agents": subs.describe()},
            config=config.to_dict(),
            tools=harness.registry.openai_tools(),
            parent={"run_dir": restart.run_dir, "turn": restart.turn} if restart else None,
        )
        steps = start_recording(world, out, config.record_steps, restart.turn if restart else 1)  # None when off
        writer = EpisodeWriter(out, info, overwrite=overwrite, first_turn=restart.turn if restart else 1)
        for role, name, privileged in harness.backends():
            writer.note_backend(role, name, privileged=privileged)
        if restart is not None:
            writer.record_inherited(restart.memory_record())
        pilot.reset(world.instruction)
        feedback = restart.memory[-1][2] if restart and restart.memory else None
        resume = restart.memory if restart else None
        while True:
            reason = harness.control.budget_exhausted()
            if reason:
                failure = reason
                break
            feedback = _turn(config, world, harness, pilot, writer, feedback, by_role, on_turn, resume)
            if steps is not None:
                steps.end_turn(harness.control.turns)
            resume = None
            if world.success():
                terminated_by, failure = "success", None
                break
            if harness.finished:
                terminated_by = "finish_task"
                failure = None if world.success() else "the pilot ended the episode before the goal was reached"
                break
    except _Stop as e:
        terminated_by, failure, crash = e.terminated_by, e.reason, e.detail
    except ConfigError:  # the recorded turn cannot be restored: nothing was written, the caller says why
        raise
    except SimulatorError as e:
        terminated_by, failure = "simulator_error", str(e)
    except Exception as e:  # a bug: the episode failed, the trace says why
        terminated_by, failure, crash = "internal_error", f"{type(e).__name__}: {e}", traceback.format_exc()
    finally:
        success = False
        try:
            success = bool(world.success())
        except Exception:  # a crashed simulator has no verdict: the episode failed
            pass
        if not success and failure is None:
            failure = "goal not reached"
        privileged_uses = sorted(world.privileged_uses)
        if steps is not None:
            steps.close()
        if writer is not None:
            try:
                writer.record_final_state(world.get_state())
                if harness is not None:
                    writer.record_final_session(save_session(harness))
            except Exception:  # a crashed simulator has no state to keep; the turns are already on disk
                pass
            writer.finish(
                success=success,
                failure_reason=None if success else failure,
                agent_success=harness.agent_verdict if harness else None,
                terminated_by=terminated_by,
                privileged_uses=privileged_uses,
                traceback=crash,
            )
            writer.close()
            write_report(out)
        _close(subs, harness, world, pilot)
    if terminated_by == "internal_error" and _strict():
        raise RuntimeError(f"internal error in the episode (WAA_STRICT): {failure}\n{crash}")
    return EpisodeResult(
        task=config.task,
        init_index=config.init,
        success=success,
        turns=harness.control.turns if harness else 0,
        physical_ops=harness.control.physical_ops if harness else 0,
        wall_s=time.monotonic() - t0,
        terminated_by=terminated_by,
        failure_reason=None if success else failure,
        folder=out,
        agent_verdict=harness.agent_verdict if harness else None,
        usage={**_usage_totals(by_role), "privileged_uses": privileged_uses},
        usage_by_role=by_role,
        skills=_skills_record(harness),
    )


def _close(*closables: Any) -> None:
    """Close what the episode built (idempotent), then let kept renderers go."""
    for c in closables:
        if c is not None:
            c.close()
    release_current()  # kept renderers may draw in another thread next (the GUI's next episode)


def _skills_record(harness: Any) -> dict[str, Any] | None:
    agent = getattr(harness, "skills", None) if harness is not None else None
    return agent.library.info.to_record() if agent is not None else None


def _restore(world: Any, harness: Any, restart: Restart) -> None:
    """Put the world and the harness where the parent was at ``restart.turn``.

    Raises:
        ConfigError: If the recorded state does not fit this world (another task, arrays of the
            wrong size, values that are not finite).
    """
    try:
        world.set_state(restart.state)
    except (WorldError, ValueError, TypeError, KeyError) as e:
        raise ConfigError(f"{restart.run_dir}: the state of turn {restart.turn} does not fit the world: {e}") from None
    for tool, arguments, fb in restart.memory:
        harness.control.record_feedback(tool, arguments, fb)
    if restart.session is not None:
        restore_session(harness, restart.session)


def _rendered_input(view: PilotView, canvas_rel: str) -> tuple[dict[str, Any], dict[str, bytes]]:
    """The request a model would have been sent in this state, and the images it names besides the Canvas
    (an inline skill's reference images, stored under ``images/`` like those a model was sent)."""
    image = {"type": "image_url", "image_url": {"url": IMAGE_SCHEME + canvas_rel}}
    messages, images = split_images(build_messages(view, image, encode=lambda im: image_part(im, _RENDERED)))
    return {"messages": messages, "tools": view.tools, "rendered": True}, images


def _turn(config, world, harness, pilot, writer, feedback, by_role, on_turn, resume=None) -> Feedback:
    """One turn; raises :class:`_Stop` when the pilot cannot go on."""
    sw: dict[str, float] = {}
    t = time.monotonic()
    turn = harness.control.turns + 1
    seed = harness.motion.seed_turn(config.task, config.init, turn)
    state = world.get_state()
    session = save_session(harness)
    canvas = harness.build_canvas()
    view = PilotView(
        turn=turn,
        instruction=world.instruction,
        context=harness.context_text(),
        canvas=canvas,
        profile=harness.profile,
        coordinate_text=harness.coordinate_text(),
        tools=harness.registry.openai_tools(),
        feedback=feedback,
        skills=harness.skill_catalogue(),
        skill_mode=harness.skill_mode(),
        skill_images=harness.skill_images(),
    )
    seen_context = harness.control.snapshot()
    sw["observe_s"], t = time.monotonic() - t, time.monotonic()
    transcript = Transcript()
    with transcript.recording():
        try:
            if resume:
                writer.note_resumed(pilot.resume(resume, view))
            action = pilot.act(view)
        except PilotHandover as e:  # nothing was decided this turn: the continuation decides it
            _record_failed_turn(writer, transcript)
            raise _Stop("handed_over", str(e)) from None
        except (PilotError, ModelError) as e:
            _record_failed_turn(writer, transcript)
            raise _Stop("pilot_error", str(e)) from None
        except Exception as e:
            _record_failed_turn(writer, transcript)
            raise _Stop("pilot_crash", f"the pilot crashed: {type(e).__name__}: {e}", traceback.format_exc()) from None
        sw["pilot_s"], t = time.monotonic() - t, time.monotonic()
        if action.format_error:
            call, feedback = harness.refuse_format(action.name, action.format_error, action.detail)
        else:
            call, feedback = harness.call(action.name, action.arguments)
        sw["tool_s"] = time.monotonic() - t
    main = next((c for c in transcript.calls if c.role == "main"), None)
    rendered_images: dict[str, bytes] = {}
    if main is not None:
        request = {"messages": main.messages, "tools": main.tools or [], "rendered": False}
        prompt = _user_text(main.messages)
    else:
        request, rendered_images = _rendered_input(view, writer.canvas_rel())
        prompt = _user_text(request["messages"])
    turn_usage = transcript.usage_by_role()
    for role, u in turn_usage.items():
        acc = by_role.setdefault(role, {})
        for k, v in u.items():
            acc[k] = acc.get(k, 0) + v
    writer.record_turn(
        prompt=prompt,
        call=call,
        feedback=feedback,
        canvas=canvas.image,
        state=state,
        context=seen_context,
        skill_guidance=seen_context.get("skill_guidance"),  # what the pilot was shown
        pilot_output=action.text,
        timing={**sw, **{f"canvas_{k}_s": v for k, v in harness.workspace.timings.items()}},
        usage={**_pilot_counters(action.usage), **_usage_totals(turn_usage)},
        input=request,
        model_calls=transcript.calls,
        images=rendered_images,
        session=session,
        extra={"planner_seed": seed, "canvas_calibration": canvas.calibration()},
    )
    if on_turn is not None:
        on_turn(turn, call.name, feedback.message, feedback.ok)
    return feedback


def _pilot_counters(usage: dict[str, Any]) -> dict[str, float]:
    """The pilot's own counters (``format_errors``, ``human_turns`` …); model usage comes from the transcript."""
    return {"format_errors": 0, **numeric_counters(usage)}


def _user_text(messages: list[dict[str, Any]]) -> str:
    for m in messages:
        if m.get("role") == "user":
            content = m["content"]
            if isinstance(content, str):
                return content
            return "\n".join(p.get("text", "") for p in content if p.get("type") == "text")
    return ""


def _record_failed_turn(writer: EpisodeWriter, transcript: Transcript) -> None:
    """Keep the model calls of a turn that produced no decision (the endpoint failed)."""
    if transcript.calls:
        writer.note_failed_calls(transcript.calls)


def run_task(
    task: str,
    init: int,
    pilot: Pilot,
    out: str | Path,
    config: EpisodeConfig | None = None,
    on_turn: TurnCallback | None = None,
) -> EpisodeResult:
    """Shortcut: ``pilot`` on ``task`` at ``init`` into ``out`` (the rest of the document from ``config``)."""
    base = (config or EpisodeConfig()).to_dict()
    base.update(task=task, init=init, out=str(out))
    base["pilot"] = {"type": pilot.name or "scripted", "options": {}}
    return run_episode(EpisodeConfig.from_dict(base), pilot, on_turn, overwrite=True)
