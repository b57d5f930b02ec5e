"""The control-rate stream of an episode folder (``waa run --record-steps HZ``): layout, writer, reader.

Layout inside the episode folder (beside the turn-level format of :mod:`waa.traces.records`)::

    steps/steps.json        the header: STEPS_FORMAT, rate, control rate, cameras and image size,
                            and the meaning of every array (frame, unit, absolute or delta)
    steps/chunk_0000.npz    samples in time order, one chunk per turn that moved the simulator
    steps/chunk_0001.npz    (a long execution is split every ``chunk_len`` samples); each holds:
        t                  (N,)    sim time (s) of the sample
        turn               (N,)    the turn whose tool call was executing
        joint_positions    (N, 7)  arm joint angles (rad)
        gripper_opening    (N,)    distance between the finger pads (m)
        tcp_position       (N, 3)  finger-pad midpoint, robot base frame (m)
        tcp_quat_xyzw      (N, 4)  tool orientation, robot base frame
        joint_target       (N, 7)  commanded absolute joint-position target of this step (rad)
        gripper_closed     (N,)    commanded gripper state (True = close)
        env_action         (N, 8)  the controller's own action: normalised joint deltas + gripper -1/+1
        jpeg/<camera>      (B,)    uint8: the JPEG files of that camera's N frames, concatenated
        jpeg_end/<camera>  (N,)    int64: end offset of each frame in ``jpeg/<camera>``

A sample is the state a control step's command was chosen in, with that command: observation
and action at the same time ``t``. Chunks are written whole (temporary name, fsync, rename) after
every turn, so a killed episode keeps every turn it finished. Everything is read back through
:class:`~waa.traces.recorded.RecordedFolder` (``allow_pickle=False``, bounded sizes, every JPEG
decoded with the pixel cap).
"""

from __future__ import annotations

import io
import json
import os
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from PIL import Image

from waa.traces.errors import RecordedDataError
from waa.traces.recorded import RecordedFolder, decode_image
from waa.traces.records import STEPS_DIR
from waa.traces.writer import write_durable

#: Version of the steps layout above.
STEPS_FORMAT = 1
STEPS_HEADER = f"{STEPS_DIR}/steps.json"
IMAGE_PREFIX = "image/"
#: Chunks a reader accepts per allowed turn (a long execution is split into several).
MAX_CHUNKS_PER_TURN = 10

#: The numeric arrays of a chunk: (per-sample shape, dtype kind, meaning). Written into the header too.
FIELDS: dict[str, tuple[tuple[int, ...], str, str]] = {
    "t": ((), "f", "sim time (s)"),
    "turn": ((), "i", "turn whose tool call was executing"),
    "joint_positions": ((7,), "f", "arm joint angles (rad), absolute"),
    "gripper_opening": ((), "f", "distance between the finger pads (m)"),
    "tcp_position": ((3,), "f", "finger-pad midpoint (m), robot base frame, absolute"),
    "tcp_quat_xyzw": ((4,), "f", "tool orientation (x, y, z, w), robot base frame, absolute"),
    "joint_target": ((7,), "f", "commanded arm joint-position target of the step (rad), absolute"),
    "gripper_closed": ((), "b", "commanded gripper state (true = close)"),
    "env_action": ((8,), "f", "controller action: joint deltas normalised to [-1, 1] by max_joint_step, gripper -1/+1"),
}


@dataclass
class StepsHeader:
    """``steps/steps.json``.

    Attributes:
        hz: Samples per second of sim time.
        control_hz: The controller's rate (a sample every ``control_hz / hz`` steps).
        cameras: Recorded cameras.
        size: Edge of the square images (px).
        fields: Meaning of every array.
        format: :data:`STEPS_FORMAT`.
    """

    hz: float
    control_hz: float
    cameras: list[str]
    size: int
    fields: dict[str, str] = field(default_factory=lambda: {k: v[2] for k, v in FIELDS.items()})
    format: int = STEPS_FORMAT


class StepsWriter:
    """Writes ``steps/`` of one episode folder (:class:`~waa.traces.writer.EpisodeWriter` has removed an older one).

    Args:
        folder: The episode folder.
        header: What the stream is.
        jpeg_quality: JPEG quality of the frames (1-95).
    """

    def __init__(self, folder: str | Path, header: StepsHeader, jpeg_quality: int = 90) -> None:
        self.folder = Path(folder)
        (self.folder / STEPS_DIR).mkdir(parents=True, exist_ok=True)
        self.header = header
        self.jpeg_quality = int(jpeg_quality)
        self.chunks = 0
        self.samples = 0
        self.bytes = 0
        write_durable(self.folder / STEPS_HEADER, json.dumps(header.__dict__, indent=2).encode())

    def write(self, chunk: dict[str, NDArray[Any]], turn: int) -> Path:
        """Write one chunk of samples (arrays from :class:`waa.world.step_recorder.StepRecorder`) of ``turn``."""
        n = len(chunk["t"])
        arrays: dict[str, NDArray[Any]] = {k: np.asarray(chunk[k]) for k in FIELDS if k != "turn"}
        arrays["turn"] = np.full(n, int(turn), dtype=np.int64)
        for cam in self.header.cameras:
            frames = chunk[IMAGE_PREFIX + cam]
            data, ends = [], []
            for rgb in frames:
                buf = io.BytesIO()
                Image.fromarray(rgb).save(buf, format="JPEG", quality=self.jpeg_quality)
                data.append(buf.getvalue())
                ends.append(sum(map(len, data)))
            arrays[f"jpeg/{cam}"] = np.frombuffer(b"".join(data), dtype=np.uint8)
            arrays[f"jpeg_end/{cam}"] = np.asarray(ends, dtype=np.int64)
        buf = io.BytesIO()
        np.savez_compressed(buf, **arrays)
        path = self.folder / STEPS_DIR / f"chunk_{self.chunks:04d}.npz"
        write_durable(path, buf.getvalue())
        self.chunks += 1
        self.samples += n
        self.bytes += len(buf.getvalue())
        return path


class StepStream:
    """The control-rate stream of one episode, read back.

    Attributes:
        header: The decoded header.
        arrays: Every numeric field of :data:`FIELDS`, concatenated over the chunks in time order.
    """

    def __init__(self, header: StepsHeader, arrays: dict[str, NDArray[Any]], jpegs: dict[str, list[bytes]], where: str):
        self.header = header
        self.arrays = arrays
        self._jpegs = jpegs
        self._where = where

    def __len__(self) -> int:
        return len(self.arrays["t"])

    def frames(self, camera: str) -> Iterator[NDArray[np.uint8]]:
        """The frames of ``camera`` as (H, W, 3) uint8 arrays, in sample order.

        Raises:
            RecordedDataError: For a frame that is no image of the header's size.
        """
        for i, data in enumerate(self._jpegs[camera]):
            yield np.asarray(self._decode(camera, i, data))

    def jpegs(self, camera: str) -> Iterator[bytes]:
        """The JPEG files of ``camera``'s frames, each checked to decode as an image of the header's size."""
        for i, data in enumerate(self._jpegs[camera]):
            self._decode(camera, i, data)
            yield data

    def _decode(self, camera: str, i: int, data: bytes) -> Image.Image:
        im = decode_image(data, f"{self._where}: frame {i} of {camera}").convert("RGB")
        if im.size != (self.header.size, self.header.size):
            raise RecordedDataError(f"{self._where}: frame {i} of {camera} is {im.size}, not {self.header.size}²")
        return im


def has_steps(files: RecordedFolder) -> bool:
    """Whether the episode folder of ``files`` has a ``steps/`` entry (a link out of it counts: reading refuses it)."""
    return os.path.lexists(files.root / STEPS_DIR)


def read_steps(files: RecordedFolder) -> StepStream:
    """The stream of the episode folder of ``files``.

    Raises:
        RecordedDataError: ``FILE: reason`` for a missing or malformed header or chunk (wrong shapes,
            lengths that disagree, numbers that are not finite, time running backwards), or a
            ``steps/`` folder, header or chunk that leads out of the episode folder.
    """
    header = _header(files)
    folder = files.path(STEPS_DIR, "steps folder")
    chunks = sorted(f"{STEPS_DIR}/{n}" for n in os.listdir(folder) if n.startswith("chunk_") and n.endswith(".npz"))
    if not chunks:
        raise RecordedDataError(f"{files.name(STEPS_DIR)}: the stream has no chunk files")
    if len(chunks) > MAX_CHUNKS_PER_TURN * files.limits.turns:
        raise RecordedDataError(f"{files.name(STEPS_DIR)}: {len(chunks)} chunk files; refused")
    parts: dict[str, list[NDArray[Any]]] = {k: [] for k in FIELDS}
    jpegs: dict[str, list[bytes]] = {c: [] for c in header.cameras}
    for rel in chunks:
        arrays = files.load_npz(rel, "steps chunk")  # a chunk linking out of the folder is refused here
        n = _check_chunk(arrays, files.name(rel))
        for k in FIELDS:
            parts[k].append(arrays[k])
        for cam in header.cameras:
            jpegs[cam] += _split_jpegs(arrays, cam, n, files.name(rel))
    stream = {k: np.concatenate(v) for k, v in parts.items()}
    if np.any(np.diff(stream["t"]) <= 0):
        raise RecordedDataError(f"{files.name(STEPS_DIR)}: sample times do not increase over the chunks")
    return StepStream(header, stream, jpegs, files.name(STEPS_DIR))


def _header(files: RecordedFolder) -> StepsHeader:
    d = files.read_json(STEPS_HEADER, "steps header")
    where = files.name(STEPS_HEADER)
    if not isinstance(d, dict) or d.get("format") != STEPS_FORMAT:
        got = d.get("format") if isinstance(d, dict) else d
        raise RecordedDataError(f"{where}: not a steps header of format {STEPS_FORMAT} (format {got!r})")
    try:
        header = StepsHeader(
            hz=float(d["hz"]),
            control_hz=float(d["control_hz"]),
            cameras=[str(c) for c in d["cameras"]],
            size=int(d["size"]),
            fields=dict(d.get("fields") or {}),
        )
    except (KeyError, TypeError, ValueError) as e:
        raise RecordedDataError(f"{where}: malformed steps header: {type(e).__name__}: {e}") from None
    if not (0 < header.hz <= header.control_hz) or not 8 <= header.size <= 1024:
        raise RecordedDataError(f"{where}: rate {header.hz} / control rate {header.control_hz} / size {header.size}")
    if any(not c or "/" in c or c.startswith(".") for c in header.cameras):
        raise RecordedDataError(f"{where}: camera names must be plain names, got {header.cameras}")
    return header


def _check_chunk(arrays: dict[str, NDArray[Any]], where: str) -> int:
    """The number of samples of a chunk after checking every field's shape, kind and finiteness."""
    missing = [k for k in FIELDS if k not in arrays]
    if missing:
        raise RecordedDataError(f"{where}: member(s) {', '.join(missing)} missing")
    n = len(arrays["t"]) if arrays["t"].ndim == 1 else -1
    for k, (shape, kind, _) in FIELDS.items():
        a = arrays[k]
        if a.shape != (n, *shape) or a.dtype.kind not in {"f": "f", "i": "iu", "b": "b"}[kind]:
            want = f"({n}, {', '.join(map(str, shape))}) of kind {kind}"
            raise RecordedDataError(f"{where}: {k} has shape {a.shape} {a.dtype}, expected {want}")
        if kind == "f" and not np.all(np.isfinite(a)):
            raise RecordedDataError(f"{where}: {k} holds numbers that are not finite")
    if n < 1:
        raise RecordedDataError(f"{where}: a chunk without samples")
    return n


def _split_jpegs(arrays: dict[str, NDArray[Any]], cam: str, n: int, where: str) -> list[bytes]:
    data, ends = arrays.get(f"jpeg/{cam}"), arrays.get(f"jpeg_end/{cam}")
    if data is None or ends is None:
        raise RecordedDataError(f"{where}: the frames of camera {cam!r} are missing")
    if data.dtype != np.uint8 or data.ndim != 1 or ends.shape != (n,) or ends.dtype.kind not in "iu":
        raise RecordedDataError(f"{where}: the frames of camera {cam!r} are malformed")
    bounds = np.concatenate([[0], ends]).astype(np.int64)
    if np.any(np.diff(bounds) <= 0) or bounds[-1] != len(data):
        raise RecordedDataError(f"{where}: the frame offsets of camera {cam!r} do not fit its data")
    raw = data.tobytes()
    return [raw[a:b] for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
