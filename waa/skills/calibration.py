"""The calibration file beside a reference image: which Canvas panel it was cropped from, and its camera.

::

    {"panel": "contact_side", "title": ..., "rect": [x, y, w, h], "canvas_size": [W, H],
     "camera": {"name", "width", "height", "K": 3x3, "T_base_cam": 4x4} | null, "source": {...}}

``camera`` is ``null`` for a whole frame read from a file that recorded none (an HDF5 camera image).
The file is machine-written (by ``waa skills capture`` or the Editor's staging), so a value of the
wrong kind means the file is damaged or crafted: it is refused, not listed as a problem to edit.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from waa.skills.recorded import finite_in
from waa.traces.errors import RecordedDataError

REQUIRED = ("panel", "rect", "camera")
CAMERA_FIELDS = ("name", "width", "height", "K", "T_base_cam")
#: Largest width or height a panel or camera may claim, px.
MAX_SIDE = 100_000


def _int(v: Any, where: str, low: int) -> int:
    if isinstance(v, bool) or not isinstance(v, int) or not low <= v <= MAX_SIDE:
        raise RecordedDataError(f"{where} must be a whole number in [{low}, {MAX_SIDE}] (got {v!r})")
    return v


def _matrix(v: Any, shape: tuple[int, int], where: str) -> np.ndarray:
    ok = isinstance(v, list) and len(v) == shape[0] and all(isinstance(r, list) and len(r) == shape[1] for r in v)
    if not ok or not all(isinstance(x, int | float) and not isinstance(x, bool) for r in v for x in r):
        got = np.shape(v) if isinstance(v, list) else type(v).__name__
        raise RecordedDataError(f"{where} must be a {shape[0]}x{shape[1]} matrix of numbers (got {got})")
    return np.asarray(v, dtype=np.float64)


def _camera(cam: Any, where: str) -> None:
    if not isinstance(cam, dict):
        raise RecordedDataError(f"{where}: 'camera' must be an object or null (got {type(cam).__name__})")
    missing = [k for k in CAMERA_FIELDS if k not in cam]
    if missing:
        raise RecordedDataError(f"{where}: 'camera' lacks {', '.join(missing)}")
    if not isinstance(cam["name"], str):
        raise RecordedDataError(f"{where}: camera.name must be a text")
    _int(cam["width"], f"{where}: camera.width", 1)
    _int(cam["height"], f"{where}: camera.height", 1)
    K = _matrix(cam["K"], (3, 3), f"{where}: camera.K")
    T = _matrix(cam["T_base_cam"], (4, 4), f"{where}: camera.T_base_cam")
    if not (K[0, 0] > 0 and K[1, 1] > 0 and np.allclose(K[2], [0.0, 0.0, 1.0])):
        raise RecordedDataError(f"{where}: camera.K is no pinhole intrinsic matrix [[fx,0,cx],[0,fy,cy],[0,0,1]]")
    R = T[:3, :3]
    if not (np.allclose(R @ R.T, np.eye(3), atol=1e-6) and np.linalg.det(R) > 0 and np.allclose(T[3], [0, 0, 0, 1])):
        raise RecordedDataError(f"{where}: camera.T_base_cam is no rigid transform (rotation and translation)")


def calibration_missing(data: Any, where: str) -> list[str]:
    """Required fields ``data`` lacks (an authoring problem); what it holds is checked completely.

    Args:
        data: The decoded calibration file.
        where: The file, for messages.

    Raises:
        RecordedDataError: ``FILE: reason`` for a value of the wrong kind: not an object, a non-finite
            number, a rectangle that is not four whole numbers, a K that is not 3x3, a pose that is no
            rigid transform.
    """
    if not isinstance(data, dict):
        raise RecordedDataError(f"{where}: a calibration must be a JSON object (got {type(data).__name__})")
    finite_in(data, where)
    if "panel" in data and not isinstance(data["panel"], str):
        raise RecordedDataError(f"{where}: 'panel' must be a text (got {data['panel']!r})")
    if "rect" in data:
        rect = data["rect"]
        if not isinstance(rect, list) or len(rect) != 4:
            raise RecordedDataError(f"{where}: 'rect' must be [x, y, width, height] (got {rect!r})")
        for name, v, low in zip(("x", "y", "width", "height"), rect, (0, 0, 1, 1), strict=True):
            _int(v, f"{where}: rect {name}", low)
    if "canvas_size" in data:
        size = data["canvas_size"]
        if not isinstance(size, list) or len(size) != 2:
            raise RecordedDataError(f"{where}: 'canvas_size' must be [width, height] (got {size!r})")
        for v in size:
            _int(v, f"{where}: canvas_size", 1)
    if data.get("camera") is not None:
        _camera(data["camera"], where)
    return [k for k in REQUIRED if k not in data]
