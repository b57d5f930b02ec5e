"""Checked reads from a demonstration HDF5 file: numeric datasets, image datasets and text attributes.

Everything in such a file is data from elsewhere: a dataset is read only after its declared
size, shape and kind are checked (and its values found finite), an image dataset is checked for
its shape and pixel count before any frame of it is read, an attribute for its stored size before
it is read at all.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from waa.traces.errors import RecordedDataError
from waa.traces.recorded import ReadLimits, loads_json

#: Largest text attribute read (``problem_info``, ``env_args``: a few kB; a model XML: up to a few hundred kB).
MAX_ATTR_BYTES = 8 << 20


def array(ds: Any, where: str, limits: ReadLimits, columns: int | None = None) -> np.ndarray:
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


def check_images(obs: Any, key: str | None, n: int, where: str, limits: ReadLimits) -> None:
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


def text_attr(obj: Any, key: str, where: str, limit: int = MAX_ATTR_BYTES) -> str | None:
    """The text attribute ``key`` of an HDF5 group (``None`` if absent), bounded to ``limit`` bytes.

    A fixed-length string is refused from its stored size before it is read. A variable-length one (what
    h5py writes for ``str``) keeps its text in the file's heap, uncompressed: it is never larger than the
    file, and is refused once read.

    Raises:
        RecordedDataError: If it is over ``limit`` bytes, not text, or not UTF-8.
    """
    import h5py

    if key not in obj.attrs:
        return None

    def refuse(size: int) -> RecordedDataError:
        return RecordedDataError(f"{where}: attribute {key!r} has {size} bytes, over the limit of {limit}")

    size = h5py.h5a.open(obj.id, key.encode()).get_storage_size()
    if size > limit:
        raise refuse(size)
    raw = obj.attrs[key]
    if isinstance(raw, np.ndarray) and raw.shape == () or isinstance(raw, np.generic):
        raw = raw.item()
    if isinstance(raw, bytes):
        try:
            raw = raw.decode("utf-8")
        except UnicodeDecodeError:
            raise RecordedDataError(f"{where}: attribute {key!r} is not UTF-8 text") from None
    if not isinstance(raw, str):
        raise RecordedDataError(f"{where}: attribute {key!r} is not text")
    if len(raw) > limit // 4 and len(raw.encode("utf-8")) > limit:  # a UTF-8 character is at most 4 bytes
        raise refuse(len(raw.encode("utf-8")))
    return raw


def json_attr(obj: Any, key: str, where: str) -> dict[str, Any] | None:
    """The JSON object in text attribute ``key`` (``None`` if absent, not JSON or not an object)."""
    try:
        raw = text_attr(obj, key, where, limit=1 << 20)
        info = loads_json(raw, f"{where}: attribute {key}") if raw is not None else None
    except RecordedDataError:
        return None
    return info if isinstance(info, dict) else None
