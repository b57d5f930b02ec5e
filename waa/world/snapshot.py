"""``waa snapshot``: images of every camera and the fused point cloud of a scene."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

from PIL import Image

from waa.world.factory import make_world

SNAPSHOT_CAMERAS = ("agentview", "robot0_eye_in_hand", "frontview", "sideview", "birdview")


def write_snapshot(
    task: str,
    init_index: int,
    out: str | Path,
    cameras: Sequence[str] | None = None,
    size: int = 256,
) -> list[Path]:
    """Write ``<camera>.png`` per camera, ``scene.ply`` and ``snapshot.json`` into ``out``.

    Returns the written paths. ``snapshot.json`` holds the instruction, each camera's
    calibration and the robot state, so the images can be related back to 3-D.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    world = make_world(task, init_index)
    written: list[Path] = []
    try:
        names = list(cameras) if cameras else [c for c in SNAPSHOT_CAMERAS if c in world.camera_names()]
        obs = world.observe(names, size)
        for name, frame in obs.frames.items():
            p = out / f"{name}.png"
            Image.fromarray(frame.rgb).save(p)
            written.append(p)
        cloud = world.scene_point_cloud(size=size)
        written.append(cloud.write_ply(out / "scene.ply"))
        meta = {
            "task": task,
            "init_index": init_index,
            "instruction": world.instruction,
            "success": world.success(),
            "cameras": {n: f.camera.to_dict() for n, f in obs.frames.items()},
            "robot": {
                "joint_positions": obs.robot.joint_positions.tolist(),
                "gripper_opening": obs.robot.gripper_opening,
                "tcp_position": obs.robot.tcp_position.tolist(),
                "tcp_quat_xyzw": obs.robot.tcp_quat_xyzw.tolist(),
            },
            "point_cloud": {"file": "scene.ply", "points": len(cloud), "frame": "robot base"},
        }
        p = out / "snapshot.json"
        p.write_text(json.dumps(meta, indent=2))
        written.append(p)
    finally:
        world.close()
    return written
