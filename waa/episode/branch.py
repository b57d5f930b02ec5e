"""Continue a recorded episode from any turn, with any pilot.

The parent's ``episode.json`` holds its whole config, so the harness is rebuilt exactly; the
world is restored to the simulator state recorded at the start of turn ``N``, the control
memory is replayed from the parent's turns ``1..N-1`` (the same calls and feedback), and the
references and Contact-view memory come back from the turn's session snapshot. The parent's
turn ``N`` itself is not replayed: the new pilot decides it. The branch is a new trace whose
``episode.json`` names its parent and turn. This is what the GUI's "continue from here" and
"take over" run.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from waa.agents.pilot import Pilot
from waa.config_codec import ConfigError, set_path
from waa.episode.config import EpisodeConfig
from waa.episode.loop import EpisodeResult, Restart, TurnCallback, print_turn, run_episode
from waa.tools import Feedback
from waa.traces.reader import EpisodeTrace


def restart_point(run_dir: str | Path, turn: int) -> tuple[EpisodeConfig, Restart]:
    """The parent's config and everything needed to resume at the start of ``turn``.

    ``turn`` may be any recorded turn or the one after the last (the episode's final state and
    session: where an episode handed over to another pilot stopped). A parent that is itself a
    branch contributes its own parent's control memory first, so the history is whole.

    Raises:
        ConfigError: If the folder is no episode, the turn is out of range, or it has no recorded state.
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
    if turn <= last:
        rec = trace.turn(turn)
        state, session_rel = trace.load_state(rec), rec.session
    else:
        state, session_rel = trace.load_final_state(), trace.episode.get("final_session")
    if state is None:
        raise ConfigError(f"turn {turn} of {run_dir} has no recorded simulator state")
    session = (trace.folder / session_rel).read_bytes() if session_rel else None
    config = EpisodeConfig.from_dict(trace.episode["config"])
    return config, Restart(str(Path(run_dir)), turn, state, session, _memory(trace, turn))


def _memory(trace: EpisodeTrace, turn: int) -> list[tuple[str, dict[str, Any], Feedback]]:
    """``(tool, arguments, feedback)`` of every turn before ``turn``, through the trace's ancestors."""
    parent = trace.episode.get("parent") or {}
    memory: list[tuple[str, dict[str, Any], Feedback]] = []
    if parent.get("run_dir") and parent.get("turn"):
        try:
            memory = _memory(EpisodeTrace.open(parent["run_dir"]), int(parent["turn"]))
        except Exception as e:
            raise ConfigError(f"{trace.folder} continues {parent['run_dir']}, which cannot be read: {e}") from None
    for t in trace.turns:
        if t.turn < turn:
            fb = t.feedback
            memory.append(
                (
                    t.call["name"],
                    t.call.get("arguments") or {},
                    Feedback(fb["ok"], fb["message"], fb.get("data") or {}, fb["moved_robot"]),
                )
            )
    return memory


def branch_episode(
    run_dir: str | Path,
    turn: int,
    overrides: dict[str, Any] | None = None,
    pilot: Pilot | None = None,
    on_turn: TurnCallback | None = print_turn,
) -> EpisodeResult:
    """Run a new episode that continues ``run_dir`` from the start of ``turn``.

    Args:
        run_dir: The parent episode folder.
        turn: 1-based parent turn to continue from.
        overrides: Dotted config paths to change (``{"pilot.type": "openai", "out": ...}``).
        pilot: A pre-built pilot (the GUI's person); else built from the (overridden) config.
        on_turn: Per-turn callback.
    """
    config, restart = restart_point(run_dir, turn)
    data = config.to_dict()
    data["out"] = None
    for path, value in (overrides or {}).items():
        set_path(data, path, value)
    if not data.get("out"):
        parent = Path(run_dir)
        data["out"] = str(parent.parent / f"{parent.name}_branch_t{turn}_{data['pilot']['type']}")
    return run_episode(EpisodeConfig.from_dict(data), pilot, on_turn, overwrite=True, restart=restart)
