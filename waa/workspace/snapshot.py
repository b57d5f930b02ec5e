"""``write_canvas``: the Canvas of a task's initial state as a PNG (what ``waa canvas`` runs).

With ``preview=True`` a sample ghost is drawn. Until the motion room's proposal is
wired in, the sample is :func:`sample_ghost_configuration`: the current arm
configuration with a few joints turned by a few degrees (a goal a few centimetres
away, gripper half closed), which exercises exactly the drawing path a real
proposal's ``q_goal`` will take.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from waa.perception.source import make_source
from waa.workspace.builder import Overlays, VisualWorkspace, WorkspaceConfig
from waa.workspace.ghost import GhostSpec

#: Joint offsets (deg) of the sample ghost: shoulder/elbow/wrist turned slightly.
SAMPLE_OFFSETS_DEG = (6.0, 5.0, 0.0, 6.0, 0.0, -4.0, 10.0)


def sample_ghost_configuration(q: NDArray[np.float64], limits: NDArray[np.float64]) -> GhostSpec:
    """A goal near ``q`` (within the joint ``limits``, (7, 2)) for a sample preview."""
    q_goal = np.clip(np.asarray(q, dtype=np.float64) + np.deg2rad(SAMPLE_OFFSETS_DEG), limits[:, 0], limits[:, 1])
    return GhostSpec(tuple(float(v) for v in q_goal), gripper_opening=0.04, label="sample (not a plan)")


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
        ghost = None
        if preview:
            ghost = sample_ghost_configuration(world.robot_state().joint_positions, world.joint_limits)
        canvas = ws.build_canvas(world, overlays=Overlays(ghost=ghost))
        canvas.meta.update({"task": task, "init_index": init_index, "instruction": world.instruction})
        if ghost is not None:
            canvas.meta["ghost"] = {"q_goal": list(ghost.q_goal), "note": ghost.label}
        return canvas.save(out)
    finally:
        ws.close()
        world.close()
