"""``write_canvas``: the Canvas of a task's initial state as a PNG (what ``waa canvas`` runs).

With ``preview=True`` a sample proposal is rehearsed by the motion room (the TCP
moved by :data:`SAMPLE_OFFSET_M` from where it is: IK + collision-checked plan) and
its goal configuration is drawn as the purple ghost, with its feasibility in the
calibration JSON.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from waa.perception.sources.base import make_source
from waa.workspace.builder import Overlays, VisualWorkspace, WorkspaceConfig
from waa.workspace.ghost import GhostSpec

#: Where the sample proposal moves the TCP (base frame, m): forward and down.
SAMPLE_OFFSET_M = (0.06, 0.0, -0.08)


def sample_proposal_ghost(world) -> tuple[GhostSpec | None, dict]:
    """Rehearse the sample proposal; its ghost (``None`` if IK failed) and feasibility."""
    from waa.motion import MotionBackend

    target = world.robot_state().tcp_position + np.asarray(SAMPLE_OFFSET_M)
    p = MotionBackend(world).propose(target)
    info = {"target": target.tolist(), "feasibility": p.feasibility.to_dict()}
    if p.q_goal is None:
        return None, info
    return GhostSpec(tuple(float(v) for v in p.q_goal), label="sample proposal"), info


def write_canvas(
    task: str,
    init_index: int = 0,
    source: str = "sim",
    out: Path | str = "canvas.png",
    preview: bool = False,
    config: WorkspaceConfig | None = None,
) -> Path:
    """Build ``task`` at ``init_index``, compose its Canvas with ``source`` and save it.

    Args:
        task: Registry name (``libero_pro/spatial_swap/3`` ...).
        init_index: Init state index.
        source: Point-cloud source name (``sim`` or ``rgbd``).
        out: PNG path; the panels' calibration is written beside it as ``.json``.
        preview: Draw a sample ghost (see the module docstring).
        config: Workspace settings.

    Returns:
        The PNG path.
    """
    from waa.world import make_world

    src = make_source(source)  # fail on a bad source name before building a world
    world = make_world(task, init_index)
    ws = VisualWorkspace(src, config)
    try:
        ghost, info = sample_proposal_ghost(world) if preview else (None, {})
        canvas = ws.build_canvas(world, overlays=Overlays(ghost=ghost))
        canvas.meta.update({"task": task, "init_index": init_index, "instruction": world.instruction})
        if preview:
            canvas.meta["preview"] = {**info, "q_goal": None if ghost is None else list(ghost.q_goal)}
        return canvas.save(out)
    finally:
        ws.close()
        world.close()
