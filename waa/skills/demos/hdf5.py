"""LIBERO / robomimic demonstration files (HDF5) as demonstrations.

Layout read (both projects write it)::

    data/                      attrs: problem_info (LIBERO, JSON with language_instruction), env_args (JSON)
      demo_0/
        actions                (T, 7): delta position, delta rotation, gripper (-1 open, +1 close)
        obs/<camera>_rgb       (T, H, W, 3) uint8 (LIBERO; robomimic names it <camera>_image)
        obs/ee_pos, ee_ori     (T, 3) each; ee_ori is axis-angle (LIBERO)
        obs/robot0_eef_pos, robot0_eef_quat   (T, 3), (T, 4) xyzw (robomimic)
        obs/gripper_states     (T, 2) finger joint positions (robomimic: robot0_gripper_qpos)

Axis-angle orientations are converted to quaternions (xyzw). Nothing here is privileged: the
files hold proprioception and camera images; no simulator state is replayed.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from waa.skills.demos.errors import DemoError
from waa.skills.demos.types import DemoFrame, Demonstration

_POS_KEYS = ("ee_pos", "robot0_eef_pos")
_GRIPPER_KEYS = ("gripper_states", "robot0_gripper_qpos")


def axis_angle_to_quat(rotvec: np.ndarray) -> np.ndarray:
    """Axis-angle vectors (..., 3) (direction = axis, norm = angle in rad) to unit quaternions xyzw."""
    return Rotation.from_rotvec(np.asarray(rotvec, float).reshape(-1, 3)).as_quat().reshape(*np.shape(rotvec)[:-1], 4)


def _instruction(data: Any, path: Path) -> str:
    for key in ("problem_info", "env_args"):
        raw = data.attrs.get(key)
        if raw is None:
            continue
        try:
            info = json.loads(raw)
        except (TypeError, ValueError):
            continue
        text = info.get("language_instruction") or (info.get("env_kwargs") or {}).get("language_instruction")
        if text:
            return " ".join(text) if isinstance(text, list) else str(text)
    return path.stem.replace("_", " ")


def _first(obs: Any, keys: tuple[str, ...]) -> np.ndarray | None:
    for k in keys:
        if k in obs:
            return np.asarray(obs[k])
    return None


def _camera_key(obs: Any, camera: str | None) -> str | None:
    names = [k for k in obs if k.endswith(("_rgb", "_image"))]
    if camera is not None:
        for k in (f"{camera}_rgb", f"{camera}_image"):
            if k in obs:
                return k
        raise DemoError(f"no camera {camera!r} in the file; image datasets are: {', '.join(names) or 'none'}")
    return next((k for k in names if k.startswith("agentview")), names[0] if names else None)


def _orientation(obs: Any, n: int) -> np.ndarray | None:
    if "robot0_eef_quat" in obs:
        return np.asarray(obs["robot0_eef_quat"], float)
    if "ee_ori" in obs:
        return axis_angle_to_quat(np.asarray(obs["ee_ori"], float))
    if "ee_states" in obs and np.shape(obs["ee_states"])[-1] == 6:
        return axis_angle_to_quat(np.asarray(obs["ee_states"], float)[:, 3:6])
    return None


def _read_demo(path: Path, key: str, group: Any, instruction: str, camera: str | None, flip: bool) -> Demonstration:
    where = f"{path}:data/{key}"
    if "actions" not in group or "obs" not in group:
        raise DemoError(f"{where} has no 'actions' or 'obs': not a LIBERO/robomimic demonstration")
    actions = np.asarray(group["actions"], float)
    obs = group["obs"]
    n = len(actions)
    if n == 0:
        raise DemoError(f"{where} has no timesteps")
    pos = _first(obs, _POS_KEYS)
    quat = _orientation(obs, n)
    grip = _first(obs, _GRIPPER_KEYS)
    for name, arr in (("end-effector position", pos), ("orientation", quat), ("gripper state", grip)):
        if arr is not None and len(arr) != n:
            raise DemoError(f"{where}: {name} has {len(arr)} rows but actions has {n}")
    image_key = _camera_key(obs, camera)
    frames = []
    for t in range(n):
        f = DemoFrame(t, action={"vector": [round(float(v), 5) for v in actions[t]], "moved_robot": True})
        if actions.shape[1] >= 7:
            f.gripper_closed = bool(actions[t, -1] > 0)
        if pos is not None:
            f.ee_position = [round(float(v), 5) for v in pos[t]]
        if quat is not None:
            f.ee_quat_xyzw = [round(float(v), 6) for v in quat[t]]
        if grip is not None:
            f.gripper_opening = round(float(grip[t][0] - grip[t][-1]) if len(grip[t]) > 1 else float(grip[t][0]), 5)
        f.image = f"data/{key}/obs/{image_key}#{t}" if image_key else None
        frames.append(f)

    def load(frame: DemoFrame) -> np.ndarray | None:
        if image_key is None:
            return None
        import h5py

        with h5py.File(path, "r") as h:
            img = np.asarray(h[f"data/{key}/obs/{image_key}"][frame.index], dtype=np.uint8)
        return np.ascontiguousarray(img[::-1]) if flip else img

    return Demonstration(
        source="hdf5",
        path=path,
        name=f"{path.name}#{key}",
        instruction=instruction,
        frames=frames,
        pilot="expert",
        success=True,
        image_loader=load,
    )


def _demo_number(key: str) -> tuple[int, str]:
    tail = key.split("_", 1)[1]
    return (int(tail), key) if tail.isdigit() else (1 << 30, key)


def read_hdf5(path: str | Path, camera: str | None = None, flip: bool = True) -> list[Demonstration]:
    """Every ``data/demo_*`` of a LIBERO / robomimic file, in demo-number order.

    Args:
        path: The ``.hdf5`` file.
        camera: Camera to take images from (default: ``agentview``, else the first image dataset).
        flip: Flip images vertically (robosuite renders them upside down and the files keep that).

    Raises:
        DemoError: If the file cannot be opened or does not have that layout.
    """
    import h5py

    path = Path(path)
    try:
        h = h5py.File(path, "r")
    except OSError as e:
        raise DemoError(f"cannot open {path} as HDF5: {e}") from e
    with h:
        if "data" not in h:
            raise DemoError(f"{path} has no 'data' group: not a LIBERO/robomimic demonstration file")
        data = h["data"]
        keys = sorted((k for k in data if k.startswith("demo_")), key=_demo_number)
        if not keys:
            raise DemoError(f"{path}: 'data' holds no demo_* groups")
        instruction = _instruction(data, path)
        return [_read_demo(path, k, data[k], instruction, camera, flip) for k in keys]
