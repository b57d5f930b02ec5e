"""Frames from a demonstration's recorded observations (``data/demo_N/obs``): proprioception and camera images.

Read keys (LIBERO and robomimic both write them; either may be missing)::

    obs/ee_pos, ee_ori              (T, 3) each; ee_ori is axis-angle (LIBERO); or obs/ee_states (T, 6)
    obs/robot0_eef_pos, robot0_eef_quat   (T, 3), (T, 4) xyzw (robomimic)
    obs/gripper_states              (T, 2) finger joint positions (robomimic: robot0_gripper_qpos)
    obs/<camera>_rgb                (T, H, W, 3) uint8 (LIBERO; robomimic names it <camera>_image)

Axis-angle orientations are converted to quaternions (xyzw). Nothing here is privileged.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from waa.skills.demos.errors import DemoError
from waa.skills.demos.hdf5_checks import array, check_images
from waa.skills.demos.types import DemoFrame
from waa.traces.errors import RecordedDataError
from waa.traces.recorded import ReadLimits, RecordedFolder

_POS_KEYS = ("ee_pos", "robot0_eef_pos")
_GRIPPER_KEYS = ("gripper_states", "robot0_gripper_qpos")


def axis_angle_to_quat(rotvec: np.ndarray) -> np.ndarray:
    """Axis-angle vectors (..., 3) (direction = axis, norm = angle in rad) to unit quaternions xyzw."""
    return Rotation.from_rotvec(np.asarray(rotvec, float).reshape(-1, 3)).as_quat().reshape(*np.shape(rotvec)[:-1], 4)


def _first(obs: Any, keys: tuple[str, ...], where: str, limits: ReadLimits) -> np.ndarray | None:
    for k in keys:
        if k in obs:
            return array(obs[k], f"{where}/obs/{k}", limits)
    return None


def camera_key(obs: Any, camera: str | None) -> str | None:
    """The image dataset of ``camera`` (default: ``agentview``, else the first one; ``None`` without images)."""
    names = [k for k in obs if k.endswith(("_rgb", "_image"))]
    if camera is not None:
        for k in (f"{camera}_rgb", f"{camera}_image"):
            if k in obs:
                return k
        raise DemoError(f"no camera {camera!r} in the file; image datasets are: {', '.join(names) or 'none'}")
    return next((k for k in names if k.startswith("agentview")), names[0] if names else None)


def _orientation(obs: Any, where: str, limits: ReadLimits) -> np.ndarray | None:
    if "robot0_eef_quat" in obs:
        return array(obs["robot0_eef_quat"], f"{where}/obs/robot0_eef_quat", limits, 4)
    if "ee_ori" in obs:
        return axis_angle_to_quat(array(obs["ee_ori"], f"{where}/obs/ee_ori", limits, 3))
    if "ee_states" in obs and np.shape(obs["ee_states"])[-1] == 6:
        return axis_angle_to_quat(array(obs["ee_states"], f"{where}/obs/ee_states", limits, 6)[:, 3:6])
    return None


def obs_frames(
    obs: Any | None, actions: np.ndarray, key: str, camera: str | None, where: str, limits: ReadLimits
) -> tuple[list[DemoFrame], str | None]:
    """One frame per timestep from the actions and the observations; also the image dataset's name.

    Raises:
        DemoError: For observations whose rows do not match the actions, or an unknown camera.
        RecordedDataError: For a dataset over its limits, of the wrong shape, or not finite.
    """
    n = len(actions)
    pos = _first(obs, _POS_KEYS, where, limits) if obs is not None else None
    quat = _orientation(obs, where, limits) if obs is not None else None
    grip = _first(obs, _GRIPPER_KEYS, where, limits) if obs is not None else None
    if pos is not None and pos.shape[1] != 3:
        raise RecordedDataError(f"{where}: end-effector position has shape {pos.shape}, expected ({n}, 3)")
    for name, arr in (("end-effector position", pos), ("orientation", quat), ("gripper state", grip)):
        if arr is not None and len(arr) != n:
            raise DemoError(f"{where}: {name} has {len(arr)} rows but actions has {n}")
    image_key = camera_key(obs, camera) if obs is not None else None
    if obs is not None:
        check_images(obs, image_key, n, where, limits)
    elif camera is not None:
        raise DemoError(f"{where} has no observations: no camera {camera!r}")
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
    return frames, image_key


def image_loader(
    folder: RecordedFolder, rel: str, key: str, image_key: str | None, flip: bool
) -> Callable[[DemoFrame], np.ndarray | None]:
    """Loads a frame's recorded camera image, the file opened through its folder again (its links checked)."""
    where = f"{Path(folder.name(rel))}:data/{key}"

    def load(frame: DemoFrame) -> np.ndarray | None:
        if image_key is None:
            return None
        try:
            with folder.open_hdf5(rel, "demonstration file") as h:
                img = np.asarray(h[f"data/{key}/obs/{image_key}"][frame.index], dtype=np.uint8)
        except RecordedDataError as e:
            raise DemoError(str(e)) from None
        except (OSError, KeyError, ValueError, IndexError) as e:
            raise DemoError(f"{where}: cannot read the image of frame {frame.index}: {e}") from None
        return np.ascontiguousarray(img[::-1]) if flip else img

    return load
