"""Continue a recorded episode from any turn, with any pilot.

The parent's ``episode.json`` holds its whole config, so the harness is rebuilt exactly; the
world is restored to the simulator state recorded at the start of turn ``N``, the control
memory is replayed from the parent's turns ``1..N-1`` (the same calls and feedback), and the
references and Contact-view memory come back from the turn's session snapshot (a JSON document
and its arrays, checked field by field: :mod:`waa.harness.snapshot`). The parent's
turn ``N`` itself is not replayed: the new pilot decides it. The branch is a new trace whose
``episode.json`` names its parent and turn, and which keeps the control memory it inherited in
its own folder, so branching a branch reads only that folder. This is what the GUI's "continue
from here" and "take over" run.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from waa.agents.pilot import Pilot
from waa.config_codec import ConfigError, set_path
from waa.episode.config import EpisodeConfig
from waa.episode.loop import EpisodeResult, Restart, TurnCallback, print_turn, run_episode
from waa.harness.snapshot import SessionSnapshotError, decode_session
from waa.tools import Feedback
from waa.traces.errors import TraceFormatError
from waa.traces.reader import EpisodeTrace


def restart_point(run_dir: str | Path, turn: int) -> tuple[EpisodeConfig, Restart]:
    """The parent's config and everything needed to resume at the start of ``turn``.

    ``turn`` may be any recorded turn or the one after the last (the episode's final state and
    session: where an episode handed over to another pilot stopped). A parent that is itself a
    branch contributes its own parent's control memory first, so the history is whole.

    Raises:
        ConfigError: If the folder is no episode, the turn is out of range, it has no recorded state,
            or a file it needs is refused (a pickle snapshot, a path out of the folder, a bad field).
    """
    try:
        trace = EpisodeTrace.open(run_dir)
    except Exception as e:
        raise ConfigError(f"--branch {run_dir}: {e}") from None
    first = trace.turns[0].turn if trace.turns else int((trace.episode.get("parent") or {}).get("turn") or 1)
    last = first + len(trace) - 1
    if not first <= turn <= last + 1:
        end = f"or {last + 1}: its end"
        raise ConfigError(f"--turn {turn} is out of range: {run_dir} has turns {first}..{last} ({end})")
    if not trace.episode.get("config", {}).get("harness"):
        raise ConfigError(f"{run_dir} was recorded before episode configs were kept in traces; it cannot be branched")
    try:
        if turn <= last:
            try:
                rec = trace.turn(turn)
            except KeyError as e:  # a line of the parent was unreadable (its problems say why)
                raise ConfigError(f"{e.args[0]}; problems: {'; '.join(trace.problems[:3]) or 'none'}") from None
            state, session_rel = trace.load_state(rec), rec.session
        else:
            state, session_rel = trace.load_final_state(), trace.episode.get("final_session")
        if state is None:
            raise ConfigError(f"turn {turn} of {run_dir} has no recorded simulator state")
        session = None
        if session_rel:
            doc, arrays = trace.load_session(session_rel)
            try:
                session = decode_session(doc, arrays)
            except SessionSnapshotError as e:
                raise ConfigError(f"{trace.files.name(session_rel)}: {e}") from None
        memory = _memory(trace, turn)
        config = EpisodeConfig.from_dict(trace.episode["config"])
    except TraceFormatError as e:
        raise ConfigError(str(e)) from None
    return config, Restart(str(Path(run_dir)), turn, state, session, memory)


def _feedback(d: Any, where: str) -> Feedback:
    if not isinstance(d, dict) or not isinstance(d.get("ok"), bool) or not isinstance(d.get("message"), str):
        raise TraceFormatError(f"{where}: a feedback record needs ok (true/false) and message (text)")
    data = d.get("data") or {}
    if not isinstance(data, dict):
        raise TraceFormatError(f"{where}: feedback data must be an object")
    return Feedback(d["ok"], d["message"], data, bool(d.get("moved_robot")))


def _call(d: Any, where: str) -> tuple[str, dict[str, Any]]:
    if not isinstance(d, dict) or not isinstance(d.get("name"), str):
        raise TraceFormatError(f"{where}: a call record needs a name")
    arguments = d.get("arguments") or {}
    if not isinstance(arguments, dict):
        raise TraceFormatError(f"{where}: call arguments must be an object")
    return d["name"], arguments


def _memory(trace: EpisodeTrace, turn: int) -> list[tuple[str, dict[str, Any], Feedback]]:
    """``(tool, arguments, feedback)`` of every turn before ``turn``: the memory a branch inherited
    (from its own ``states/inherited.json``), then its own turns. Nothing outside the folder is read."""
    parent = trace.episode.get("parent") or {}
    memory: list[tuple[str, dict[str, Any], Feedback]] = []
    if parent.get("run_dir") and parent.get("turn"):
        rel = parent.get("inherited")
        if not rel:
            raise TraceFormatError(
                f"{trace.files.name('episode.json')}: a branch recorded before trace format 3 keeps its earlier "
                "turns in its parent's folder, which is not read; branch from the parent instead"
            )
        items = trace.files.read_json(rel, "inherited control memory")
        if not isinstance(items, list):
            raise TraceFormatError(f"{trace.files.name(rel)}: must be a list of turns")
        for i, item in enumerate(items):
            where = f"{trace.files.name(rel)}[{i}]"
            if not isinstance(item, dict):
                raise TraceFormatError(f"{where}: must be an object")
            name, arguments = _call(item, where)
            memory.append((name, arguments, _feedback(item.get("feedback"), where)))
    for t in trace.turns:
        if t.turn < turn:
            where = f"{trace.files.name('turns.jsonl')}: turn {t.turn}"
            name, arguments = _call(t.call, where)
            memory.append((name, arguments, _feedback(t.feedback, where)))
    return memory


def branch_episode(
    run_dir: str | Path,
    turn: int,
    overrides: dict[str, Any] | None = None,
    pilot: Pilot | None = None,
    on_turn: TurnCallback | None = print_turn,
    point: tuple[EpisodeConfig, Restart] | None = None,
) -> EpisodeResult:
    """Run a new episode that continues ``run_dir`` from the start of ``turn``.

    Args:
        run_dir: The parent episode folder.
        turn: 1-based parent turn to continue from.
        overrides: Dotted config paths to change (``{"pilot.type": "openai", "out": ...}``).
        pilot: A pre-built pilot (the GUI's person); else built from the (overridden) config.
        on_turn: Per-turn callback.
        point: ``restart_point(run_dir, turn)`` when the caller has already read and checked it.
    """
    config, restart = point or restart_point(run_dir, turn)
    data = config.to_dict()
    data["out"] = None
    for path, value in (overrides or {}).items():
        set_path(data, path, value)
    if not data.get("out"):
        parent = Path(run_dir)
        data["out"] = str(parent.parent / f"{parent.name}_branch_t{turn}_{data['pilot']['type']}")
    return run_episode(EpisodeConfig.from_dict(data), pilot, on_turn, overwrite=True, restart=restart)
