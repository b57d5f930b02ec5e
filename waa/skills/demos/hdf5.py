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

A file from elsewhere is data: it is opened through :meth:`RecordedFolder.open_hdf5` (external
links and virtual-dataset sources that leave its folder are refused), every numeric dataset is
checked for its declared size, shape and finite values before it is used, images for their shape
and pixel count before a frame is read.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from waa.skills.demos.errors import DemoError
from waa.skills.demos.types import DemoFrame, Demonstration
from waa.skills.recorded import relative_to
from waa.traces.errors import RecordedDataError
from waa.traces.recorded import ReadLimits, RecordedFolder, loads_json

_POS_KEYS = ("ee_pos", "robot0_eef_pos")
_GRIPPER_KEYS = ("gripper_states", "robot0_gripper_qpos")
_MAX_ATTR_BYTES = 1 << 20


def axis_angle_to_quat(rotvec: np.ndarray) -> np.ndarray:
    """Axis-angle vectors (..., 3) (direction = axis, norm = angle in rad) to unit quaternions xyzw."""
    return Rotation.from_rotvec(np.asarray(rotvec, float).reshape(-1, 3)).as_quat().reshape(*np.shape(rotvec)[:-1], 4)


def _instruction(data: Any, path: Path) -> str:
    for key in ("problem_info", "env_args"):
        raw = data.attrs.get(key)
        if raw is None or not isinstance(raw, str | bytes) or len(raw) > _MAX_ATTR_BYTES:
            continue
        try:
            info = loads_json(raw, f"{path}: data.attrs[{key}]")
        except RecordedDataError:
            continue
        if not isinstance(info, dict):
            continue
        kwargs = info.get("env_kwargs") if isinstance(info.get("env_kwargs"), dict) else {}
        text = info.get("language_instruction") or kwargs.get("language_instruction")
        if text:
            return " ".join(str(t) for t in text) if isinstance(text, list) else str(text)
    return path.stem.replace("_", " ")


def _array(ds: Any, where: str, limits: ReadLimits, columns: int | None = None) -> np.ndarray:
    """A numeric dataset read whole: its declared size bounded first, its shape ``(T, columns)``, finite values."""
    import h5py

    if not isinstance(ds, h5py.Dataset):
        raise RecordedDataError(f"{where}: not a dataset")
    if ds.dtype.kind not in "biuf":
        raise RecordedDataError(f"{where}: holds {ds.dtype} values, not numbers")
    if ds.size * ds.dtype.itemsize > limits.array_bytes:
        raise RecordedDataError(f"{where}: {ds.size * ds.dtype.itemsize} bytes, over the limit of {limits.array_bytes}")
    if len(ds.shape) != 2 or (columns is not None and ds.shape[1] != columns) or ds.shape[1] < 1:
        want = f"(T, {columns})" if columns is not None else "(T, N)"
        raise RecordedDataError(f"{where}: shape {ds.shape}, expected {want}")
    arr = np.asarray(ds[()], dtype=np.float64)
    if not np.all(np.isfinite(arr)):
        raise RecordedDataError(f"{where}: holds values that are not finite (NaN or infinity)")
    return arr


def _first(obs: Any, keys: tuple[str, ...], where: str, limits: ReadLimits) -> np.ndarray | None:
    for k in keys:
        if k in obs:
            return _array(obs[k], f"{where}/obs/{k}", limits)
    return None


def _camera_key(obs: Any, camera: str | None) -> str | None:
    names = [k for k in obs if k.endswith(("_rgb", "_image"))]
    if camera is not None:
        for k in (f"{camera}_rgb", f"{camera}_image"):
            if k in obs:
                return k
        raise DemoError(f"no camera {camera!r} in the file; image datasets are: {', '.join(names) or 'none'}")
    return next((k for k in names if k.startswith("agentview")), names[0] if names else None)


def _orientation(obs: Any, where: str, limits: ReadLimits) -> np.ndarray | None:
    if "robot0_eef_quat" in obs:
        return _array(obs["robot0_eef_quat"], f"{where}/obs/robot0_eef_quat", limits, 4)
    if "ee_ori" in obs:
        return axis_angle_to_quat(_array(obs["ee_ori"], f"{where}/obs/ee_ori", limits, 3))
    if "ee_states" in obs and np.shape(obs["ee_states"])[-1] == 6:
        return axis_angle_to_quat(_array(obs["ee_states"], f"{where}/obs/ee_states", limits, 6)[:, 3:6])
    return None


def _images(obs: Any, key: str | None, n: int, where: str, limits: ReadLimits) -> None:
    """Check an image dataset before any frame of it is read: (T, H, W, 3) bytes, frames within the pixel cap."""
    import h5py

    if key is None:
        return
    ds = obs[key]
    if not isinstance(ds, h5py.Dataset) or ds.dtype != np.uint8:
        raise RecordedDataError(f"{where}/obs/{key}: images must be a uint8 dataset")
    if len(ds.shape) != 4 or ds.shape[0] != n or ds.shape[3] != 3 or min(ds.shape[1:3]) < 1:
        raise RecordedDataError(f"{where}/obs/{key}: shape {ds.shape}, expected ({n}, H, W, 3)")
    if ds.shape[1] * ds.shape[2] > limits.image_pixels:
        raise RecordedDataError(f"{where}/obs/{key}: {ds.shape[2]}x{ds.shape[1]} pixels, over {limits.image_pixels}")


def _read_demo(
    folder: RecordedFolder, rel: str, key: str, group: Any, instruction: str, camera: str | None, flip: bool
) -> Demonstration:
    path = Path(folder.name(rel))
    where = f"{path}:data/{key}"
    if "actions" not in group or "obs" not in group:
        raise DemoError(f"{where} has no 'actions' or 'obs': not a LIBERO/robomimic demonstration")
    actions = _array(group["actions"], f"{where}/actions", folder.limits)
    obs = group["obs"]
    n = len(actions)
    if n == 0:
        raise DemoError(f"{where} has no timesteps")
    pos = _first(obs, _POS_KEYS, where, folder.limits)
    quat = _orientation(obs, where, folder.limits)
    grip = _first(obs, _GRIPPER_KEYS, where, folder.limits)
    if pos is not None and pos.shape[1] != 3:
        raise RecordedDataError(f"{where}: end-effector position has shape {pos.shape}, expected ({n}, 3)")
    for name, arr in (("end-effector position", pos), ("orientation", quat), ("gripper state", grip)):
        if arr is not None and len(arr) != n:
            raise DemoError(f"{where}: {name} has {len(arr)} rows but actions has {n}")
    image_key = _camera_key(obs, camera)
    _images(obs, image_key, n, where, folder.limits)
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
        try:  # opened through the folder again: the links are checked on every open
            with folder.open_hdf5(rel, "demonstration file") as h:
                img = np.asarray(h[f"data/{key}/obs/{image_key}"][frame.index], dtype=np.uint8)
        except RecordedDataError as e:
            raise DemoError(str(e)) from None
        except (OSError, KeyError, ValueError, IndexError) as e:
            raise DemoError(f"{where}: cannot read the image of frame {frame.index}: {e}") from None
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


def read_hdf5(
    path: str | Path, camera: str | None = None, flip: bool = True, folder: RecordedFolder | None = None
) -> list[Demonstration]:
    """Every ``data/demo_*`` of a LIBERO / robomimic file, in demo-number order.

    Args:
        path: The ``.hdf5`` file.
        camera: Camera to take images from (default: ``agentview``, else the first image dataset).
        flip: Flip images vertically (robosuite renders them upside down and the files keep that).
        folder: The folder the file was given in; its external links and virtual-dataset sources must stay
            inside it (default: the file's own folder).

    Raises:
        DemoError: If the file cannot be opened, is refused (a link out, a truncated file, values that are
            not finite, arrays of the wrong shape or over the size limit), or does not have that layout.
    """
    path = Path(path)
    try:
        folder = folder or RecordedFolder(path.parent)
        rel = relative_to(folder, path)
        with folder.open_hdf5(rel, "demonstration file") as h:
            if "data" not in h:
                raise DemoError(f"{path} has no 'data' group: not a LIBERO/robomimic demonstration file")
            data = h["data"]
            keys = sorted((k for k in data if k.startswith("demo_")), key=_demo_number)
            if not keys:
                raise DemoError(f"{path}: 'data' holds no demo_* groups")
            instruction = _instruction(data, path)
            return [_read_demo(folder, rel, k, data[k], instruction, camera, flip) for k in keys]
    except RecordedDataError as e:
        raise DemoError(str(e)) from None
    except (OSError, KeyError, ValueError, TypeError, RuntimeError) as e:  # a damaged file fails on reading
        raise DemoError(f"{path}: not a readable demonstration file: {' '.join(str(e).split())}") from None
