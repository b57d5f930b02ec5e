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

    Raises:
        ConfigError: If the folder is no episode, the turn is out of range, or it has no recorded state.
    """
    try:
        trace = EpisodeTrace.open(run_dir)
    except Exception as e:
        raise ConfigError(f"--branch {run_dir}: {e}") from None
    n = len(trace)
    if not 1 <= turn <= n:
        raise ConfigError(f"--turn {turn} is out of range: {run_dir} has turns 1..{n}")
    if not trace.episode.get("config", {}).get("harness"):
        raise ConfigError(f"{run_dir} was recorded before episode configs were kept in traces; it cannot be branched")
    rec = trace.turn(turn)
    state = trace.load_state(rec)
    if state is None:
        raise ConfigError(f"turn {turn} of {run_dir} has no recorded simulator state")
    session = (trace.folder / rec.session).read_bytes() if rec.session else None
    memory = []
    for t in trace.turns[: turn - 1]:
        fb = t.feedback
        memory.append(
            (
                t.call["name"],
                t.call.get("arguments") or {},
                Feedback(fb["ok"], fb["message"], fb.get("data") or {}, fb["moved_robot"]),
            )
        )
    config = EpisodeConfig.from_dict(trace.episode["config"])
    return config, Restart(str(Path(run_dir)), turn, state, session, memory)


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
