"""Writing an episode folder: append-only turns, each fsynced before the next turn starts.

Order of writes per turn: Canvas PNG, state ``.npz``, then the ``turns.jsonl`` line that refers
to them — so a line on disk always points at complete files, and a process killed at any
moment leaves every finished turn readable (at worst a partial last line, which the reader
skips). ``episode.json`` is replaced atomically (write, fsync, rename).
"""

from __future__ import annotations

import io
import json
import os
import shutil
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from waa.models.transcript import ModelCall, content_ref
from waa.traces.errors import TraceWriteError
from waa.traces.jsonable import to_jsonable
from waa.traces.records import (
    CANVAS_DIR,
    EPISODE_FILE,
    IMAGES_DIR,
    INHERITED_FILE,
    SESSION_ARRAYS_SUFFIX,
    SESSION_SUFFIX,
    STATES_DIR,
    STEPS_DIR,
    TRACE_FORMAT,
    TURNS_FILE,
    BackendUse,
    EpisodeInfo,
    TurnRecord,
)
from waa.traces.states import save_state


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:  # not supported on every platform; the data files are synced anyway
        return
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_json_atomic(path: Path, obj: Any) -> None:
    """Replace ``path`` with ``obj`` as JSON so that a reader sees the old or the new file, never half."""
    text = json.dumps(to_jsonable(obj), indent=2, ensure_ascii=False, allow_nan=False)
    write_durable(path, text.encode("utf-8"))
    _fsync_dir(path.parent)


def write_durable(path: Path, data: bytes) -> None:
    """Write ``data`` under a temporary name, fsync, then rename: ``path`` is whole or absent."""
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


#: A session snapshot as :func:`waa.harness.snapshot.save_session` makes it: a JSON document and its arrays.
Session = tuple[dict[str, Any], dict[str, np.ndarray]]


def _png_bytes(image: Any) -> bytes:
    if isinstance(image, bytes | bytearray):
        if not bytes(image[:8]) == b"\x89PNG\r\n\x1a\n":
            raise ValueError("canvas bytes are not a PNG image")
        return bytes(image)
    if isinstance(image, np.ndarray):
        if image.dtype != np.uint8 or image.ndim not in (2, 3):
            raise ValueError(f"canvas array must be uint8 HxW or HxWxC, got {image.dtype} {image.shape}")
        image = Image.fromarray(image)
    if not isinstance(image, Image.Image):
        raise ValueError(f"canvas must be a PIL image, a uint8 array or PNG bytes, got {type(image).__name__}")
    buf = io.BytesIO()
    image.save(buf, format="PNG", compress_level=1)  # ~4x faster than the default level, ~15% larger
    return buf.getvalue()


class EpisodeWriter:
    """Writes one episode folder.

    Args:
        folder: Episode folder (created; must not already hold an episode unless ``overwrite``).
        info: The episode header.
        overwrite: Replace an existing episode in ``folder``.
        clock: Wall clock (Unix seconds).
        first_turn: Number of the first turn written (a branch continues its parent's numbering).
    """

    def __init__(
        self,
        folder: str | Path,
        info: EpisodeInfo,
        overwrite: bool = False,
        clock: Callable[[], float] = time.time,
        first_turn: int = 1,
    ) -> None:
        self.folder = Path(folder)
        if (self.folder / EPISODE_FILE).exists() or (self.folder / TURNS_FILE).exists():
            if not overwrite:
                raise TraceWriteError(f"{self.folder} already holds an episode; pass overwrite=True or a new folder")
            for name in (EPISODE_FILE, TURNS_FILE, "report.html"):
                (self.folder / name).unlink(missing_ok=True)
            for sub in (CANVAS_DIR, STATES_DIR, IMAGES_DIR, STEPS_DIR):  # nothing stale from the old episode
                shutil.rmtree(self.folder / sub, ignore_errors=True)
        (self.folder / CANVAS_DIR).mkdir(parents=True, exist_ok=True)
        (self.folder / STATES_DIR).mkdir(parents=True, exist_ok=True)
        (self.folder / IMAGES_DIR).mkdir(parents=True, exist_ok=True)
        self.info = info
        self._clock = clock
        self._started = clock()
        self._turns = 0
        self._first = first_turn
        self._usage: dict[str, float] = {}
        self._usage_by_role: dict[str, dict[str, float]] = {}
        self._prompts: dict[str, str] = {}
        self._failed_calls: list[dict[str, Any]] = []
        self._final_state: str | None = None
        self._final_session: str | None = None
        self._tool_sets: dict[str, list[dict[str, Any]]] = {}
        self._phase_s: dict[str, float] = {}
        self._status = "running"
        self._outcome: dict[str, Any] = {"success": None, "agent_success": None, "terminated_by": None}
        self._failure_reason: str | None = None
        self._finished_at: float | None = None
        self._dirty = False
        self._turns_file = open(self.folder / TURNS_FILE, "ab")
        self._write_episode()

    @property
    def turns(self) -> int:
        """Turns written so far."""
        return self._turns

    def header(self) -> dict[str, Any]:
        """The current content of ``episode.json``."""
        backends = [to_jsonable(b) for b in self.info.backends]
        wall = (self._finished_at or self._clock()) - self._started
        return {
            "format": TRACE_FORMAT,
            "status": self._status,
            "task": self.info.task,
            "init_index": self.info.init_index,
            "instruction": self.info.instruction,
            "pilot": self.info.pilot,
            "backends": backends,
            "privileged": any(b["privileged"] for b in backends),
            "config": self.info.config,
            "system_prompt": self.info.system_prompt,
            "tools": self.info.tools,
            "parent": self.info.parent,
            "prompts": self._prompts,
            "tool_sets": self._tool_sets,
            "outcome": self._outcome,
            "failure_reason": self._failure_reason,
            "n_turns": self._turns,
            "timings": {
                "started_at": self._started,
                "finished_at": self._finished_at,
                "wall_s": round(wall, 3),
                "phase_totals_s": {k: round(v, 4) for k, v in self._phase_s.items()},
            },
            "usage": self._usage,
            "usage_by_role": self._usage_by_role,
            "failed_calls": self._failed_calls,
            "final_state": self._final_state,
            "final_session": self._final_session,
        }

    def _write_episode(self) -> None:
        write_json_atomic(self.folder / EPISODE_FILE, self.header())
        self._dirty = False

    def note_backend(self, role: str, name: str, privileged: bool = False, **detail: Any) -> None:
        """Record a backend the first time it is used (e.g. grounding ``sim``, privileged)."""
        for b in self.info.backends:
            if b.role == role and b.name == name:
                return
        self.info.backends.append(BackendUse(role, name, privileged, dict(detail)))
        self._write_episode()

    def canvas_rel(self, turn: int | None = None) -> str:
        """Relative path the Canvas of ``turn`` (default: the next one) is written to."""
        return f"{CANVAS_DIR}/turn_{(turn or self._first + self._turns):04d}.png"

    def tools_ref(self, tools: list[dict[str, Any]]) -> str:
        """Reference of a ``tools`` list, stored once in ``episode.json`` ``tool_sets``."""
        ref = content_ref(tools)
        if ref not in self._tool_sets:
            self._tool_sets[ref] = tools
            self._dirty = True
        return ref

    def _ref_messages(self, messages: list[dict[str, Any]]) -> list[dict[str, Any]]:
        """System prompts replaced by ``{"$ref": ...}`` into ``prompts`` (stored once per episode)."""
        out = []
        for m in messages:
            if m.get("role") == "system" and isinstance(m.get("content"), str):
                ref = content_ref(m["content"])
                if ref not in self._prompts:
                    self._prompts[ref] = m["content"]
                    self._dirty = True
                m = {**m, "content": {"$ref": ref}}
            out.append(m)
        return out

    def _write_images(self, images: dict[str, bytes]) -> None:
        for rel, data in images.items():
            path = self.folder / rel
            if not path.exists():
                write_durable(path, data)

    def _write_session(self, stem: str, session: Session) -> str:
        """``<stem>.session.npz`` (the arrays) first, then the document that names them; returns its path."""
        doc, arrays = session
        buf = io.BytesIO()
        np.savez_compressed(buf, **arrays)
        write_durable(self.folder / (stem + SESSION_ARRAYS_SUFFIX), buf.getvalue())
        rel = stem + SESSION_SUFFIX
        text = json.dumps(to_jsonable(doc), ensure_ascii=False, allow_nan=False)
        write_durable(self.folder / rel, text.encode("utf-8"))
        return rel

    def record_inherited(self, memory: list[dict[str, Any]]) -> str:
        """For a branch: the control memory of the turns before it (``states/inherited.json``), kept in its
        own folder so that reading the branch never reads its parent's."""
        write_durable(self.folder / INHERITED_FILE, json.dumps(to_jsonable(memory), allow_nan=False).encode())
        self.info.parent = {**(self.info.parent or {}), "inherited": INHERITED_FILE}
        self._write_episode()
        return INHERITED_FILE

    def _call_record(self, call: ModelCall) -> dict[str, Any]:
        self._write_images(call.images)
        rec = call.to_record(self.tools_ref)
        rec["messages"] = self._ref_messages(rec["messages"])
        acc = self._usage_by_role.setdefault(call.role, {})
        for k, v in {"calls": 1, **call.usage}.items():
            if isinstance(v, int | float) and not isinstance(v, bool):
                acc[k] = acc.get(k, 0) + v
        self._dirty = True
        return rec

    def record_final_state(self, state: dict[str, Any]) -> str:
        """The simulator state after the last turn (``states/final.npz``): what the last call left behind."""
        rel = f"{STATES_DIR}/final.npz"
        save_state(state, self.folder / rel)
        self._final_state = rel
        return rel

    def record_final_session(self, session: Session) -> str:
        """The harness session after the last turn (``states/final.session.json``), for a branch at the next turn."""
        self._final_session = self._write_session(f"{STATES_DIR}/final", session)
        return self._final_session

    def note_resumed(self, resumed: bool) -> None:
        """For a branch: whether the pilot caught up with the parent (else it started afresh)."""
        self.info.parent = {**(self.info.parent or {}), "pilot_resumed": bool(resumed)}
        self._write_episode()

    def note_failed_calls(self, calls: list[ModelCall]) -> None:
        """Keep the model calls of a turn that ended without a decision (its endpoint failed)."""
        self._failed_calls.extend(self._call_record(c) for c in calls)
        self._write_episode()

    def record_turn(
        self,
        *,
        prompt: str,
        call: Any,
        feedback: Any,
        canvas: Any = None,
        state: dict[str, Any] | None = None,
        context: dict[str, Any] | None = None,
        skill_guidance: str | None = None,
        pilot_output: str | None = None,
        timing: dict[str, float] | None = None,
        usage: dict[str, Any] | None = None,
        started_at: float | None = None,
        extra: dict[str, Any] | None = None,
        input: dict[str, Any] | None = None,
        model_calls: list[ModelCall] | None = None,
        images: dict[str, bytes] | None = None,
        session: Session | None = None,
    ) -> TurnRecord:
        """Append one turn and make it durable before returning.

        Args:
            prompt: Text the pilot received this turn.
            call: The call (``ToolCall`` or its record dict).
            feedback: The answer (``Feedback`` or its record dict).
            canvas: The Canvas image: PIL image, uint8 array or PNG bytes.
            state: ``World.get_state()`` taken when the pilot saw the Canvas.
            context: ``ControlContext.snapshot()``.
            skill_guidance, pilot_output, timing, usage, extra: See :class:`TurnRecord`.
            started_at: Unix time the turn began (default: now).
            input: The main-agent request (``messages`` with image references, ``tools``, ``rendered``).
            model_calls: Every model call of the turn; their images are written under ``images/``.
            images: Further images ``input`` names by ``waa-image:`` reference (a rendered request's).
            session: The harness session (references, view memory) at the start of the turn, as
                ``(document, arrays)`` from :func:`waa.harness.snapshot.save_session`.
        """
        if self._status != "running":
            raise TraceWriteError(f"episode in {self.folder} is {self._status}; no more turns can be added")
        n = self._first + self._turns
        canvas_rel = state_rel = None
        if canvas is not None:
            canvas_rel = f"{CANVAS_DIR}/turn_{n:04d}.png"
            data = _png_bytes(canvas)
            with open(self.folder / canvas_rel, "wb") as f:
                f.write(data)
                f.flush()
                os.fsync(f.fileno())
        if state is not None:
            state_rel = f"{STATES_DIR}/turn_{n:04d}.npz"
            save_state(state, self.folder / state_rel)
        session_rel = self._write_session(f"{STATES_DIR}/turn_{n:04d}", session) if session is not None else None
        calls = [self._call_record(c) for c in model_calls or []]
        self._write_images(images or {})
        if input is not None:
            input = dict(input)
            if "tools" in input:
                input["tools_ref"] = self.tools_ref(input.pop("tools"))
            if self.info.system_prompt is None:  # the main agent's, kept whole for readers of the header
                system = [m["content"] for m in input["messages"] if m.get("role") == "system"]
                if system and isinstance(system[0], str):
                    self.info.system_prompt, self._dirty = system[0], True
            input["messages"] = self._ref_messages(input["messages"])
        record = TurnRecord(
            turn=n,
            started_at=self._clock() if started_at is None else started_at,
            prompt=prompt,
            call=to_jsonable(call),
            feedback=to_jsonable(feedback),
            canvas=canvas_rel,
            context=to_jsonable(context or {}),
            skill_guidance=skill_guidance,
            pilot_output=pilot_output,
            timing={k: float(v) for k, v in (timing or {}).items()},
            usage=to_jsonable(usage or {}),
            state=state_rel,
            extra=to_jsonable(extra or {}),
            input=to_jsonable(input) if input is not None else None,
            model_calls=to_jsonable(calls),
            session=session_rel,
        )
        line = json.dumps(record.to_dict(), ensure_ascii=False, allow_nan=False) + "\n"
        self._turns_file.write(line.encode("utf-8"))
        self._turns_file.flush()
        os.fsync(self._turns_file.fileno())
        self._turns += 1
        for k, v in record.timing.items():
            self._phase_s[k] = self._phase_s.get(k, 0.0) + v
        for k, v in record.usage.items():
            if isinstance(v, int | float) and not isinstance(v, bool):
                self._usage[k] = self._usage.get(k, 0) + v
        if self._dirty:  # a new prompt, tool set or role usage: episode.json follows
            self._write_episode()
        return record

    def finish(
        self,
        success: bool | None,
        failure_reason: str | None = None,
        agent_success: bool | None = None,
        terminated_by: str | None = None,
        status: str = "finished",
        **outcome: Any,
    ) -> dict[str, Any]:
        """Write the outcome and close the episode; returns the final ``episode.json`` content.

        Args:
            success: The benchmark's own check (``World.success()``), ``None`` if it could not run.
            failure_reason: Why the episode failed or stopped (budget, crash, wrong placement).
            agent_success: The pilot's own claim via ``finish_task``, if it made one.
            terminated_by: What ended it: ``finish_task``, ``budget``, ``success``, ``error``...
            status: ``finished`` or ``crashed``.
            outcome: Further outcome fields (JSON-able).
        """
        if self._status != "running":
            raise TraceWriteError(f"episode in {self.folder} is already {self._status}")
        self._status = status
        self._outcome = {
            "success": success,
            "agent_success": agent_success,
            "terminated_by": terminated_by,
            **to_jsonable(outcome),
        }
        self._failure_reason = failure_reason
        self._finished_at = self._clock()
        self._turns_file.close()
        self._write_episode()
        return self.header()

    def close(self) -> None:
        """Close the turns file (an unfinished episode stays ``running`` on disk)."""
        if not self._turns_file.closed:
            self._turns_file.close()

    def __enter__(self) -> EpisodeWriter:
        return self

    def __exit__(self, exc_type: Any, exc: BaseException | None, tb: Any) -> None:
        if self._status == "running":
            if exc is not None:
                self.finish(
                    None,
                    failure_reason=f"{type(exc).__name__}: {exc}",
                    terminated_by="error",
                    status="crashed",
                )
            else:
                self.close()
