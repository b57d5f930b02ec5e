"""The episode folder format: the header, one record per turn, and the files they name.

This docstring is the format's one description; :data:`TRACE_FORMAT` is its version.

Folder layout (every path inside a record is relative to the folder, so it can be moved)::

    episode.json                  EpisodeInfo + outcome, timings, usage (rewritten atomically)
    turns.jsonl                   one TurnRecord per line, appended and fsynced every turn
    canvas/turn_0001.png          the Canvas the pilot saw on that turn
    states/turn_0001.npz          World.get_state() at the start of that turn (arrays + a JSON part)
    states/turn_0001.session.json the harness session then, for branching: references, view memory,
    states/turn_0001.session.npz  focus, skill state (JSON document + its arrays; waa.harness.snapshot)
    states/final.npz, final.session.json / .npz   the same after the last turn
    states/inherited.json         a branch's control memory of the turns before it (its parent's calls)
    images/<sha>.png              every image sent to a model, byte for byte, by content
    steps/steps.json, chunk_*.npz the control-rate stream, with ``--record-steps HZ`` only (layout: waa.traces.steps)
    report.html                   written by waa.traces.report

Everything in the folder is data: JSON (finite numbers only), ``.npz`` read with
``allow_pickle=False``, PNG / JPEG / WebP images. Readers resolve every path named inside through
:class:`waa.traces.recorded.RecordedFolder`: relative, no ``..``, no link out of the folder, and
bounded sizes (:class:`~waa.traces.recorded.ReadLimits`: one JSON line 16 MiB, one image 32 MiB and
50 MP, one array file 1 GiB uncompressed, 10,000 turns and 1 GiB of ``turns.jsonl``, 256 image
references per request).

Versions:
    1: turns, Canvas, simulator states.
    2: exact model inputs (``input``, ``model_calls``), ``prompts`` / ``tool_sets`` / ``parent`` in episode.json.
    3: session snapshots as a JSON document + ``.npz`` (format 2 wrote pickles, which are no longer read:
       such folders are still opened, reported and exported, but not branched from); a branch keeps
       the control memory it inherited in ``states/inherited.json`` instead of reading its parent's folder.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields
from typing import Any

#: Version of the trace format (see the module docstring); bump when a reader would misread older folders.
TRACE_FORMAT = 3

EPISODE_FILE = "episode.json"
TURNS_FILE = "turns.jsonl"
CANVAS_DIR = "canvas"
STATES_DIR = "states"
IMAGES_DIR = "images"
STEPS_DIR = "steps"
#: A session snapshot is ``<stem>.session.json`` with its arrays in ``<stem>.session.npz``.
SESSION_SUFFIX = ".session.json"
SESSION_ARRAYS_SUFFIX = ".session.npz"
#: A branch's inherited control memory.
INHERITED_FILE = "states/inherited.json"


@dataclass
class BackendUse:
    """One backend that produced observations or decisions (grounding, point cloud, pilot model).

    Attributes:
        role: What it was used for, e.g. ``grounding``, ``point_cloud``, ``pilot``.
        name: Backend name, e.g. ``sim``.
        privileged: Whether it reads simulator-only information (true names, segmentation, poses).
        detail: Free-form settings worth keeping (model name, endpoint without secrets).
    """

    role: str
    name: str
    privileged: bool = False
    detail: dict[str, Any] = field(default_factory=dict)


@dataclass
class EpisodeInfo:
    """What an episode was: set when it starts; outcome fields are filled when it ends.

    Attributes:
        task: Registry task name.
        init_index: Init-state index.
        instruction: The natural-language goal the pilot was given.
        pilot: Pilot description, e.g. ``{"name": "scripted"}`` or ``{"name": "openai", "model": ...}``.
        backends: Every backend used (see :class:`BackendUse`).
        config: The harness configuration (JSON-able).
        system_prompt: System prompt of the main agent (constant over the episode), if any.
        tools: The ``tools`` list offered to the pilot (OpenAI format), for SFT export.
        parent: For a branch: ``{"run_dir": ..., "turn": N}`` it continues from.
    """

    task: str
    init_index: int
    instruction: str
    pilot: dict[str, Any]
    backends: list[BackendUse] = field(default_factory=list)
    config: dict[str, Any] = field(default_factory=dict)
    system_prompt: str | None = None
    tools: list[dict[str, Any]] = field(default_factory=list)
    parent: dict[str, Any] | None = None


@dataclass
class TurnRecord:
    """Exactly what the pilot saw and did on one turn, plus the state to branch from.

    Attributes:
        turn: 1-based turn number.
        started_at: Unix time at the start of the turn.
        prompt: The exact user text of the main-agent request this turn (task, context, notes).
        input: The main-agent request: ``{"messages", "tools_ref", "rendered"}`` — exactly what was
            sent to a model pilot; for other pilots (``rendered: true``) what a model would have been
            sent in the same state. System prompts are ``{"$ref": ...}`` into episode.json ``prompts``,
            images ``waa-image:<path>`` references.
        model_calls: Every model call made during the turn (main first, then sub-agents such as
            Imagination, grounding, Skill Agent), each with its own messages, reply and usage.
        canvas: Relative path of the Canvas PNG, or ``None``.
        context: Control-context snapshot (``ControlContext.snapshot()``).
        skill_guidance: Skill text or guidance shown this turn, if any.
        pilot_output: Text the pilot wrote beside its call (e.g. OBSERVED / INTENT lines).
        call: The tool call record (``ToolCall.to_record()``: name, arguments, raw_arguments, class, error).
        feedback: The feedback record (``Feedback.to_record()``: ok, message, data, moved_robot).
        timing: Seconds per phase, e.g. ``observe_s``, ``canvas_s``, ``pilot_s``, ``tool_s``, ``total_s``.
        usage: Model usage of this turn (token counts, calls).
        state: Relative path of the simulator snapshot ``.npz``, or ``None``.
        session: Relative path of the harness session snapshot document (``.session.json``), or ``None``.
        extra: Anything else worth keeping (JSON-able).
    """

    turn: int
    started_at: float
    prompt: str
    call: dict[str, Any]
    feedback: dict[str, Any]
    canvas: str | None = None
    context: dict[str, Any] = field(default_factory=dict)
    skill_guidance: str | None = None
    pilot_output: str | None = None
    timing: dict[str, float] = field(default_factory=dict)
    usage: dict[str, Any] = field(default_factory=dict)
    state: str | None = None
    extra: dict[str, Any] = field(default_factory=dict)
    input: dict[str, Any] | None = None
    model_calls: list[dict[str, Any]] = field(default_factory=list)
    session: str | None = None

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> TurnRecord:
        """Build from a decoded line; unknown keys (newer writers) go to ``extra``."""
        known = {f.name for f in fields(cls)}
        kwargs = {k: v for k, v in d.items() if k in known}
        unknown = {k: v for k, v in d.items() if k not in known}
        if unknown:
            kwargs["extra"] = {**kwargs.get("extra", {}), **unknown}
        return cls(**kwargs)
