"""Continue a recorded episode from one of its turns, as a person or with an agent pilot.

The continuation is a new trace (beside the GUI's other episodes) made by
:func:`waa.episode.branch_episode`, which restores the parent's recorded state at that turn
and names the parent and turn in the new ``episode.json``.

Before anything starts, what the branch will read is checked (:func:`check_branch`): the episode
must lie inside the runs folder, and its config, the turn's simulator state, session snapshot and
inherited memory must read through the episode's :class:`~waa.traces.recorded.RecordedFolder`; a
refusal is answered at once with its reason instead of failing in the episode thread.
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from waa.config_codec import ConfigError
from waa.episode.branch import branch_episode, restart_point
from waa.gui.errors import RecordedError
from waa.gui.recorded import RecordedEpisode, open_episode, runs_folder
from waa.gui.session import takeover_grounding
from waa.traces.recorded import RecordedFolder

if TYPE_CHECKING:
    from waa.gui.session import GuiSession


def check_branch(runs: RecordedFolder, path: str, turn: int) -> tuple[RecordedEpisode, tuple[Any, Any]]:
    """The recorded episode ``path`` and its restart point at ``turn``, checked before anything starts.

    ``turn`` is a recorded turn or the one after the last (the episode's end: its final state). The
    restart point is what :func:`waa.episode.branch.restart_point` reads — the config, the state, the
    session snapshot and the inherited memory, each through the episode's resolver.

    Raises:
        RecordedError: 400 / 404 / 422 (see :func:`~waa.gui.recorded.open_episode`) for the episode,
            404 for a turn it does not have, 422 when what the branch needs is missing or refused.
    """
    ep = open_episode(runs, path)
    if turn != ep.last + 1:
        ep.turn(turn)  # 404 for a turn the episode does not have
    try:
        point = restart_point(ep.folder.root, turn)
    except ConfigError as e:
        raise RecordedError(422, f"{path!r} cannot be continued from turn {turn}: {e}") from None
    return ep, point


def branch_from(session: GuiSession, path: str, turn: int, pilot: str = "human", **options: Any) -> Path:
    """Start the continuation of recorded episode ``path`` (inside the runs folder) at ``turn``.

    Raises:
        RecordedError: When the episode cannot be continued from ``turn`` (see :func:`check_branch`).
        GuiError: When branching is not available or an episode is running.
    """
    ep, point = check_branch(runs_folder(session.config.runs_root), path, int(turn))
    run_dir = ep.folder.root
    stamp = time.strftime("%Y%m%d-%H%M%S", time.gmtime())
    out = Path(session.config.out_root) / "branches" / f"{run_dir.name}-turn{int(turn)}-{stamp}-{pilot}"
    harness = point[0].harness
    # a person points by clicking (the parent's backend may have been privileged); an agent keeps its own
    grounding = session.config.grounding if pilot == "human" else takeover_grounding(harness.grounding)
    harness = replace(harness, grounding=grounding)
    overrides = {"out": str(out), "pilot.type": pilot, "pilot.options": dict(options), "harness.grounding": grounding}

    def runner(p: Any, on_turn: Any) -> Any:
        return branch_episode(run_dir, int(turn), overrides, pilot=p, on_turn=on_turn, point=point)

    return session.launch(pilot, options, out, runner, {"parent": str(run_dir), "turn": int(turn)}, harness)
