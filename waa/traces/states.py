"""Compact side files for simulator snapshots (``World.get_state()``).

A snapshot is a dict whose bulky values are long lists of numbers (the MuJoCo state). Those
go into a compressed ``.npz`` as float64/int arrays, so they round-trip exactly; everything
else (task name, flags, nested dicts) is kept as JSON inside the same file. Loading never
unpickles.
"""

from __future__ import annotations

import io
import json
import os
from pathlib import Path
from typing import Any

import numpy as np

from waa.traces.errors import RecordedDataError, TraceFormatError
from waa.traces.jsonable import to_jsonable
from waa.traces.recorded import DEFAULT_LIMITS, ReadLimits, load_npz_file, loads_json

_META = "__json__"


def _is_numeric_list(v: Any) -> bool:
    if isinstance(v, np.ndarray):
        return v.dtype.kind in "biuf"
    if not isinstance(v, list) or not v:
        return False
    try:
        arr = np.asarray(v)
    except ValueError:  # ragged
        return False
    return arr.dtype.kind in "biuf" and arr.ndim >= 1


def _split(state: dict[str, Any], prefix: str, arrays: dict[str, np.ndarray]) -> dict[str, Any]:
    """JSON part of ``state``; numeric lists move to ``arrays`` under their key path."""
    meta: dict[str, Any] = {}
    for k, v in state.items():
        path = f"{prefix}{k}"
        if isinstance(v, dict):
            meta[k] = {"__dict__": _split(v, path + "/", arrays)}
        elif _is_numeric_list(v):
            arrays[path] = np.asarray(v)
            meta[k] = {"__array__": path, "list": not isinstance(v, np.ndarray)}
        else:
            meta[k] = to_jsonable(v)
    return meta


def _join(meta: dict[str, Any], arrays: Any) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in meta.items():
        if isinstance(v, dict) and "__dict__" in v:
            out[k] = _join(v["__dict__"], arrays)
        elif isinstance(v, dict) and "__array__" in v:
            arr = arrays[v["__array__"]]
            out[k] = arr.tolist() if v.get("list", True) else arr
        else:
            out[k] = v
    return out


def save_state(state: dict[str, Any], path: str | Path) -> Path:
    """Write a snapshot to ``path`` (``.npz``) and fsync it before returning."""
    path = Path(path)
    arrays: dict[str, np.ndarray] = {}
    meta = _split(dict(state), "", arrays)
    buf = io.BytesIO()
    np.savez_compressed(buf, **{_META: np.array(json.dumps(meta))}, **arrays)
    with open(path, "wb") as f:
        f.write(buf.getvalue())
        f.flush()
        os.fsync(f.fileno())
    return path


def load_state(path: str | Path, limits: ReadLimits = DEFAULT_LIMITS) -> dict[str, Any]:
    """Read a snapshot written by :func:`save_state` (lists come back as lists).

    Raises:
        TraceFormatError: If the file is not such a snapshot (no pickles are read; sizes are bounded).
    """
    path = Path(path)
    try:
        arrays = load_npz_file(path, str(path), limits)
        if _META not in arrays or arrays[_META].dtype.kind != "U" or arrays[_META].ndim != 0:
            raise RecordedDataError(f"{path}: not a simulator state (its JSON part is missing)")
        for k, v in arrays.items():
            if v.dtype.kind == "f" and not np.isfinite(v).all():
                raise RecordedDataError(f"{path}: {k} holds numbers that are not finite")
        meta = loads_json(str(arrays[_META]), str(path))
        if not isinstance(meta, dict):
            raise RecordedDataError(f"{path}: not a simulator state (its JSON part is not an object)")
        return _join(meta, {k: v for k, v in arrays.items() if k != _META})
    except (KeyError, TypeError) as e:
        raise TraceFormatError(f"{path}: not a simulator state: {type(e).__name__}: {e}") from None
