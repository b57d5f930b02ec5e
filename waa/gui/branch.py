"""Continue a recorded episode from one of its turns, as a person or with an agent pilot.

The continuation is a new trace (beside the GUI's other episodes) made by
:func:`waa.episode.branch_episode`, which restores the parent's recorded state at that turn
and names the parent and turn in the new ``episode.json``.
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from waa.gui.errors import GuiError
from waa.gui.recorded import resolve
from waa.gui.session import takeover_grounding
from waa.traces.reader import EpisodeTrace

if TYPE_CHECKING:
    from waa.gui.session import GuiSession


def branch_from(session: GuiSession, path: str, turn: int, pilot: str = "human", **options: Any) -> Path:
    """Start the continuation of recorded episode ``path`` (inside the runs folder) at ``turn``.

    Raises:
        GuiError: When the episode or turn does not exist, or branching is not available.
    """
    run_dir = resolve(session.config.runs_root, path)
    try:
        from waa.episode import EpisodeConfig, branch_episode
    except ImportError as e:
        raise GuiError(f"branching needs waa.episode.branch_episode, which is not available here: {e}") from None
    stamp = time.strftime("%Y%m%d-%H%M%S", time.gmtime())
    out = Path(session.config.out_root) / "branches" / f"{run_dir.name}-turn{int(turn)}-{stamp}-{pilot}"
    try:
        harness = EpisodeConfig.from_dict(EpisodeTrace.open(run_dir).episode["config"]).harness
    except Exception as e:  # branch_episode itself would refuse it with the same reason
        raise GuiError(f"{path!r} cannot be branched: its episode config is missing or unreadable ({e})") from None
    # a person points by clicking (the parent's backend may have been privileged); an agent keeps its own
    grounding = session.config.grounding if pilot == "human" else takeover_grounding(harness.grounding)
    harness = replace(harness, grounding=grounding)
    overrides = {"out": str(out), "pilot.type": pilot, "pilot.options": dict(options), "harness.grounding": grounding}

    def runner(p: Any, on_turn: Any) -> Any:
        return branch_episode(run_dir, int(turn), overrides, pilot=p, on_turn=on_turn)

    return session.launch(pilot, options, out, runner, {"parent": str(run_dir), "turn": int(turn)}, harness)
