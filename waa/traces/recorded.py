"""The one place where a path named inside recorded data becomes a file we read.

Episode folders, skill libraries, exported datasets and demonstration files come from elsewhere
(a paper's supplementary traces, a colleague's library). Every path they name — Canvas and
``waa-image:`` references, state files, skill reference images and calibrations, dataset images,
HDF5 files and their external links — is resolved by :class:`RecordedFolder`:

* the path must be relative, without ``..``, NUL or empty parts;
* after resolving symlinks it must still lie inside the folder (a link out is refused);
* what is read is bounded (:class:`ReadLimits`): one JSON line, one JSON document, one image
  (bytes and pixels), one array file (uncompressed), the number of turns, image references.

Nothing here runs code: JSON is read with finite numbers only, arrays with
``allow_pickle=False``, images through Pillow's decoders with a pixel cap, HDF5 files only after
every external link and virtual-dataset source in them has been checked to stay inside.
A refusal is a :class:`~waa.traces.errors.RecordedDataError` whose message reads ``FILE: reason``.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import zipfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import Any

import numpy as np
from PIL import Image

from waa.traces.errors import RecordedDataError

MiB = 1 << 20


@dataclass(frozen=True)
class ReadLimits:
    """Bounds on what one read of recorded data may take.

    Attributes:
        json_line_bytes: One line of a ``.jsonl`` file (a turn record is ~10-200 KB).
        json_file_bytes: One JSON / YAML / text document (``episode.json``, a skill card).
        image_bytes: One image file.
        image_pixels: One image's width x height (a 1024 px Canvas is ~4 MP).
        array_bytes: One ``.npz`` file, uncompressed (the members' declared sizes).
        turns: Turn records in one episode.
        turns_bytes: One ``turns.jsonl`` file.
        image_refs: Image references in one recorded request.
        hdf5_links: Links visited when checking one HDF5 file.
    """

    json_line_bytes: int = 16 * MiB
    json_file_bytes: int = 64 * MiB
    image_bytes: int = 32 * MiB
    image_pixels: int = 50_000_000
    array_bytes: int = 1024 * MiB
    turns: int = 10_000
    turns_bytes: int = 1024 * MiB
    image_refs: int = 256
    hdf5_links: int = 200_000


DEFAULT_LIMITS = ReadLimits()


def check_relative(rel: str, what: str = "path") -> PurePosixPath:
    """``rel`` as a relative POSIX path with no ``..``.

    Raises:
        RecordedDataError: For a non-string, empty, absolute, ``..``-holding or NUL-holding path.
    """
    if not isinstance(rel, str) or not rel.strip():
        raise RecordedDataError(f"{rel!r}: the {what} must be a non-empty relative path")
    if "\x00" in rel:
        raise RecordedDataError(f"{rel!r}: the {what} may not hold a NUL character")
    p = PurePosixPath(rel.replace("\\", "/"))
    if p.is_absolute() or rel.startswith(("/", "\\")) or (len(rel) > 1 and rel[1] == ":"):
        raise RecordedDataError(f"{rel}: an absolute path is refused in recorded data (the {what} must be relative)")
    if ".." in p.parts:
        raise RecordedDataError(f"{rel}: '..' is refused in recorded data (the {what} must stay inside its folder)")
    return p


def _reject_constant(name: str) -> float:
    raise ValueError(f"{name} is not a finite number")


def _finite_float(text: str) -> float:
    v = float(text)
    if not math.isfinite(v):  # 1e999 parses as infinity
        raise ValueError(f"{text} is not a finite number")
    return v


def loads_json(text: str | bytes, where: str) -> Any:
    """JSON with finite numbers only (``NaN`` / ``Infinity`` are refused).

    Raises:
        RecordedDataError: ``where: reason`` when it does not decode.
    """
    try:
        return json.loads(text, parse_constant=_reject_constant, parse_float=_finite_float)
    except (ValueError, UnicodeDecodeError, RecursionError) as e:
        raise RecordedDataError(f"{where}: not valid JSON: {e}") from None


def finite(value: Any, where: str) -> Any:
    """``value`` unchanged if every number in it is finite (floats, nested lists and dicts)."""
    if isinstance(value, float) and not math.isfinite(value):
        raise RecordedDataError(f"{where}: {value} is not a finite number")
    if isinstance(value, dict):
        for k, v in value.items():
            finite(v, f"{where}.{k}")
    elif isinstance(value, list | tuple):
        for i, v in enumerate(value):
            finite(v, f"{where}[{i}]")
    return value


class RecordedFolder:
    """A folder of recorded data from anywhere; every read of a path named inside goes through here.

    Args:
        root: The folder (an episode folder, a runs folder, a skill library, a dataset).
        limits: The bounds on what one read may take.

    Raises:
        RecordedDataError: If ``root`` is not a folder.
    """

    def __init__(self, root: str | Path, limits: ReadLimits = DEFAULT_LIMITS) -> None:
        real = Path(os.path.realpath(root))
        if not real.is_dir():
            raise RecordedDataError(f"{root}: not a folder")
        self.root = real
        self.given = Path(root)
        self.limits = limits

    def __repr__(self) -> str:
        return f"RecordedFolder({str(self.root)!r})"

    def name(self, rel: str | Path) -> str:
        """How errors name ``rel`` (the folder as the user gave it, joined with ``rel``)."""
        return str(self.given / str(rel))

    # ------------------------------------------------------------------ resolving
    def inside(self, path: str | Path) -> bool:
        """Whether ``path`` (any path, symlinks resolved) lies inside the folder."""
        real = Path(os.path.realpath(path))
        return real == self.root or self.root in real.parents

    def path(self, rel: str, what: str = "path", must_exist: bool = True) -> Path:
        """The real path of ``rel`` inside the folder.

        Raises:
            RecordedDataError: If ``rel`` is absolute, holds ``..``, leaves the folder through a
                link, or (``must_exist``) does not exist.
        """
        try:
            p = check_relative(rel, what)
        except RecordedDataError as e:
            raise RecordedDataError(f"{self.given}: {e}") from None
        real = Path(os.path.realpath(self.root / p))
        if real != self.root and self.root not in real.parents:
            raise RecordedDataError(f"{self.name(rel)}: a link leading outside {self.given} is refused")
        if must_exist and not real.exists():
            raise RecordedDataError(f"{self.name(rel)}: {what} is missing")
        return real

    def file(self, rel: str, what: str = "file", limit: int | None = None) -> Path:
        """The real path of a regular file ``rel`` inside the folder, at most ``limit`` bytes."""
        real = self.path(rel, what)
        if not real.is_file():
            raise RecordedDataError(f"{self.name(rel)}: {what} is not a regular file")
        try:
            size = real.stat().st_size
        except OSError as e:
            raise RecordedDataError(f"{self.name(rel)}: {what} cannot be read: {e.strerror or e}") from None
        if limit is not None and size > limit:
            raise RecordedDataError(f"{self.name(rel)}: {what} is {size} bytes, over the limit of {limit}")
        return real

    def exists(self, rel: str) -> bool:
        """Whether ``rel`` is a file or folder inside (``False`` also for a refused path)."""
        try:
            self.path(rel)
        except RecordedDataError:
            return False
        return True

    def subfolder(self, rel: str) -> RecordedFolder:
        """A folder inside this one, with the same limits."""
        real = self.path(rel, "folder")
        if not real.is_dir():
            raise RecordedDataError(f"{self.name(rel)}: not a folder")
        sub = RecordedFolder(real, self.limits)
        sub.given = self.given / rel
        return sub

    def walk(self, pattern: str = "*") -> Iterator[str]:
        """Relative paths of the files under the folder matching ``pattern`` (by name), sorted;
        links that leave the folder are skipped, linked folders are not descended into."""
        for dirpath, dirnames, filenames in os.walk(self.root, followlinks=False):
            dirnames.sort()
            for f in sorted(filenames):
                full = Path(dirpath) / f
                if PurePosixPath(f).match(pattern) and self.inside(full) and full.is_file():
                    yield full.relative_to(self.root).as_posix()

    # ------------------------------------------------------------------ reading
    def read_bytes(self, rel: str, what: str = "file", limit: int | None = None) -> bytes:
        """The bytes of ``rel`` (at most ``limit``, default the JSON-document limit)."""
        real = self.file(rel, what, self.limits.json_file_bytes if limit is None else limit)
        try:
            return real.read_bytes()
        except OSError as e:  # permission denied, a file that vanished or turned into a folder meanwhile
            raise RecordedDataError(f"{self.name(rel)}: {what} cannot be read: {e.strerror or e}") from None

    def read_text(self, rel: str, what: str = "file", limit: int | None = None) -> str:
        """``rel`` as UTF-8 text."""
        try:
            return self.read_bytes(rel, what, limit).decode("utf-8")
        except UnicodeDecodeError as e:
            raise RecordedDataError(f"{self.name(rel)}: not UTF-8 text: {e}") from None

    def read_json(self, rel: str, what: str = "JSON document") -> Any:
        """``rel`` decoded as JSON (finite numbers only)."""
        return loads_json(self.read_bytes(rel, what), self.name(rel))

    def read_jsonl(
        self, rel: str, max_lines: int | None = None, max_bytes: int | None = None
    ) -> Iterator[tuple[int, Any]]:
        """``(line number, decoded object or RecordedDataError)`` per non-empty line of ``rel``.

        A line over :attr:`ReadLimits.json_line_bytes` is reported (not read whole) and skipped;
        more than ``max_lines`` lines, or a file over ``max_bytes``, raise.
        """
        real = self.file(rel, "JSON-lines file", max_bytes)
        cap = self.limits.json_line_bytes
        count = 0
        try:
            f = open(real, "rb")  # noqa: SIM115 - closed by the with below; opening is what may fail
        except OSError as e:
            raise RecordedDataError(f"{self.name(rel)}: cannot be read: {e.strerror or e}") from None
        with f:
            for i in range(1, 1 << 62):
                line = f.readline(cap + 1)
                if not line:
                    return
                if len(line) > cap and not line.endswith(b"\n"):
                    while line and not line.endswith(b"\n"):  # skip the rest of the long line
                        line = f.readline(cap + 1)
                    yield i, RecordedDataError(f"{self.name(rel)}: line {i} is over {cap} bytes")
                    continue
                if not line.strip():
                    continue
                count += 1
                if max_lines is not None and count > max_lines:
                    raise RecordedDataError(f"{self.name(rel)}: more than {max_lines} records; refused")
                try:
                    yield i, loads_json(line, f"{self.name(rel)}: line {i}")
                except RecordedDataError as e:
                    yield i, e

    def open_image(self, rel: str, what: str = "image") -> Image.Image:
        """The image ``rel``, decoded and loaded (bounded bytes and pixels; PNG, JPEG or WebP)."""
        return decode_image(self.read_bytes(rel, what, self.limits.image_bytes), self.name(rel), self.limits)

    def image_bytes(self, rel: str, what: str = "image") -> bytes:
        """The bytes of image ``rel`` after checking that they decode as one."""
        data = self.read_bytes(rel, what, self.limits.image_bytes)
        decode_image(data, self.name(rel), self.limits)
        return data

    def load_npz(self, rel: str, what: str = "array file") -> dict[str, np.ndarray]:
        """Every array of the ``.npz`` file ``rel`` (no pickles; bounded uncompressed size)."""
        real = self.file(rel, what)
        return load_npz_file(real, self.name(rel), self.limits)

    def open_hdf5(self, rel: str, what: str = "HDF5 file") -> Any:
        """``rel`` opened read-only with h5py, after checking its external links and virtual sources."""
        return open_hdf5_checked(self.file(rel, what), self, self.name(rel))


def decode_image(data: bytes, where: str, limits: ReadLimits = DEFAULT_LIMITS) -> Image.Image:
    """``data`` decoded as a PNG, JPEG or WebP image of at most ``limits.image_pixels`` pixels."""
    if len(data) > limits.image_bytes:
        raise RecordedDataError(f"{where}: image is {len(data)} bytes, over the limit of {limits.image_bytes}")
    try:
        im = Image.open(io.BytesIO(data), formats=("PNG", "JPEG", "WEBP"))
        if im.width * im.height > limits.image_pixels:
            raise RecordedDataError(
                f"{where}: image is {im.width}x{im.height} pixels, over the limit of {limits.image_pixels}"
            )
        im.load()
    except RecordedDataError:
        raise
    except (OSError, ValueError, SyntaxError, Image.DecompressionBombError) as e:
        why = "not a PNG, JPEG or WebP image" if "cannot identify image file" in str(e) else str(e)
        raise RecordedDataError(f"{where}: not a readable image: {why}") from None
    return im


def load_npz_file(path: Path, where: str, limits: ReadLimits = DEFAULT_LIMITS) -> dict[str, np.ndarray]:
    """The arrays of an ``.npz`` file: ``allow_pickle=False``, members' sizes checked before reading."""
    try:
        with zipfile.ZipFile(path) as z:
            total = sum(i.file_size for i in z.infolist())
        if total > limits.array_bytes:
            raise RecordedDataError(f"{where}: arrays of {total} bytes, over the limit of {limits.array_bytes}")
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        for k, v in arrays.items():
            if not isinstance(v, np.ndarray):  # numpy hands back a member that is no .npy as raw bytes
                raise RecordedDataError(f"{where}: member {k!r} is not an array")
        return arrays
    except RecordedDataError:
        raise
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as e:
        raise RecordedDataError(f"{where}: not a readable array file: {type(e).__name__}: {e}") from None


def _hdf5_targets(h: Any, limits: ReadLimits, where: str) -> Iterator[tuple[str, str]]:
    """``(link path, file name)`` of every external link and virtual-dataset source in ``h``."""
    import h5py  # the main install has it (robosuite needs it); only demonstration readers get here

    seen = 0
    stack = [h["/"]]
    while stack:
        g = stack.pop()
        for name in g:
            seen += 1
            if seen > limits.hdf5_links:
                raise RecordedDataError(f"{where}: more than {limits.hdf5_links} links; refused")
            link = g.get(name, getlink=True)
            path = f"{g.name.rstrip('/')}/{name}"
            if isinstance(link, h5py.ExternalLink):
                yield path, link.filename
            elif isinstance(link, h5py.SoftLink):
                continue
            else:
                obj = g.get(name)
                if isinstance(obj, h5py.Group):
                    stack.append(obj)
                elif isinstance(obj, h5py.Dataset) and obj.is_virtual:
                    for src in obj.virtual_sources():
                        yield path, src.file_name


def open_hdf5_checked(path: Path, folder: RecordedFolder, where: str, depth: int = 0) -> Any:
    """``path`` opened read-only, refusing links or virtual sources that name a file outside ``folder``."""
    import h5py

    try:
        h = h5py.File(path, "r")
    except OSError as e:
        raise RecordedDataError(f"{where}: not a readable HDF5 file: {e}") from None
    try:
        for link, target in _hdf5_targets(h, folder.limits, where):
            if target in (".", ""):  # a link or source inside the same file
                continue
            rel_dir = path.parent.relative_to(folder.root)
            try:
                inner = folder.file((rel_dir / check_relative(target, "HDF5 link target")).as_posix())
            except RecordedDataError as e:
                raise RecordedDataError(f"{where}: {link} names {target!r}: {e}") from None
            if depth >= 4:
                raise RecordedDataError(f"{where}: external links nested more than 4 deep; refused")
            with contextlib.closing(open_hdf5_checked(inner, folder, where, depth + 1)):
                pass
    except RecordedDataError:
        h.close()
        raise
    except (OSError, KeyError, RuntimeError, ValueError) as e:
        h.close()
        raise RecordedDataError(f"{where}: not a readable HDF5 file: {e}") from None
    return h
