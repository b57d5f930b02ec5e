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

from waa.traces.errors import TraceFormatError
from waa.traces.jsonable import to_jsonable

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


def load_state(path: str | Path) -> dict[str, Any]:
    """Read a snapshot written by :func:`save_state` (lists come back as lists)."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z[_META]))
            return _join(meta, {k: z[k] for k in z.files if k != _META})
    except (OSError, ValueError, KeyError) as e:
        raise TraceFormatError(f"cannot read simulator state {path}: {e}") from e
