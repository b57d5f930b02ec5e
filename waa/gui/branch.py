"""Continue a recorded episode from one of its turns, as a person or with an agent pilot.

The continuation is a new trace (beside the GUI's other episodes) made by
:func:`waa.episode.branch_episode`, which restores the parent's recorded state at that turn
and names the parent and turn in the new ``episode.json``.

Before anything starts, what the branch will read is checked through the runs folder's
:class:`~waa.traces.recorded.RecordedFolder` (:func:`check_branch`): the episode, the turn's simulator
state and session snapshot, and every ancestor episode it continues must lie inside the runs folder
and be readable; a refusal is answered at once with its reason instead of failing in the episode thread.
"""

from __future__ import annotations

import os
import time
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from waa.gui.errors import GuiError, RecordedError
from waa.gui.recorded import RecordedEpisode, open_episode, recorded_file, refusals, runs_folder
from waa.gui.session import takeover_grounding
from waa.traces.recorded import RecordedFolder

if TYPE_CHECKING:
    from waa.gui.session import GuiSession

#: Most ancestors one branch may continue through (each branch of a branch adds one).
MAX_ANCESTORS = 100


def _ancestors(runs: RecordedFolder, ep: RecordedEpisode) -> None:
    """Check that every episode ``ep`` continues (``parent.run_dir``, recursively) is readable inside ``runs``."""
    seen = {ep.folder.root}
    child = ep
    while isinstance(parent := child.get("parent", dict), dict) and parent.get("run_dir"):
        run_dir = parent["run_dir"]
        where = f"{child.rel!r} continues {str(run_dir)[:200]!r}"
        if not isinstance(run_dir, str) or "\x00" in run_dir or not runs.inside(run_dir):
            raise RecordedError(422, f"{where}, which is outside the runs folder {runs.given}; it cannot be continued")
        rel = Path(os.path.realpath(run_dir)).relative_to(runs.root).as_posix()
        try:
            child = open_episode(runs, rel)
        except RecordedError as e:
            raise RecordedError(422, f"{where}, which cannot be read: {e}") from None
        if child.folder.root in seen or len(seen) > MAX_ANCESTORS:
            raise RecordedError(422, f"{where}: its ancestors loop or go deeper than {MAX_ANCESTORS}")
        seen.add(child.folder.root)


def check_branch(runs: RecordedFolder, path: str, turn: int) -> RecordedEpisode:
    """The recorded episode ``path`` after checking that it can be continued from ``turn``.

    ``turn`` is a recorded turn or the one after the last (the episode's end: its final state).

    Raises:
        RecordedError: 400 / 404 / 422 (see :func:`~waa.gui.recorded.open_episode`) for the episode, a
            turn it does not have, a missing or refused state or snapshot, an ancestor outside the runs
            folder, or a header without the episode config the branch is rebuilt from.
    """
    ep = open_episode(runs, path)
    if turn == ep.last + 1:
        state, session, at = ep.get("final_state", str), ep.get("final_session", str), "the end"
    else:
        rec = ep.turn(turn)
        state, session, at = rec.state, rec.session, f"turn {turn}"
    limits = ep.folder.limits
    state = recorded_file(ep, state, f"simulator state at {at}", limits.array_bytes)
    with refusals(422, ep.folder.name(state)):
        ep.folder.load_npz(state, "simulator state")
    if session:
        recorded_file(ep, session, f"session snapshot at {at}", limits.json_file_bytes)
    _ancestors(runs, ep)
    config = ep.get("config", dict) or {}
    if not isinstance(config.get("harness"), dict):
        raise RecordedError(422, f"{ep.rel!r} was recorded without its episode config; it cannot be continued")
    return ep


def branch_from(session: GuiSession, path: str, turn: int, pilot: str = "human", **options: Any) -> Path:
    """Start the continuation of recorded episode ``path`` (inside the runs folder) at ``turn``.

    Raises:
        RecordedError: When the episode cannot be continued from ``turn`` (see :func:`check_branch`).
        GuiError: When branching is not available or an episode is running.
    """
    ep = check_branch(runs_folder(session.config.runs_root), path, int(turn))
    try:
        from waa.episode import EpisodeConfig, branch_episode
    except ImportError as e:
        raise GuiError(f"branching needs waa.episode.branch_episode, which is not available here: {e}") from None
    run_dir = ep.folder.root
    stamp = time.strftime("%Y%m%d-%H%M%S", time.gmtime())
    out = Path(session.config.out_root) / "branches" / f"{run_dir.name}-turn{int(turn)}-{stamp}-{pilot}"
    try:
        harness = EpisodeConfig.from_dict(ep.episode["config"]).harness
    except Exception as e:  # a config from elsewhere may fail in any of its parsers; branch_episode would too
        raise RecordedError(422, f"{path!r} cannot be continued: its episode config is unreadable ({e})") from None
    # a person points by clicking (the parent's backend may have been privileged); an agent keeps its own
    grounding = session.config.grounding if pilot == "human" else takeover_grounding(harness.grounding)
    harness = replace(harness, grounding=grounding)
    overrides = {"out": str(out), "pilot.type": pilot, "pilot.options": dict(options), "harness.grounding": grounding}

    def runner(p: Any, on_turn: Any) -> Any:
        return branch_episode(run_dir, int(turn), overrides, pilot=p, on_turn=on_turn)

    return session.launch(pilot, options, out, runner, {"parent": str(run_dir), "turn": int(turn)}, harness)
