"""``waa export lerobot``: recorded episodes -> a LeRobotDataset (v3.0) a policy can be trained on.

Frames come from each episode's control-rate stream (``waa run --record-steps HZ``,
:mod:`waa.traces.steps`); the layout and the meaning of every column are in
:mod:`waa.export.lerobot_layout`. An episode without a stream is skipped with one line saying so
(the turn-level trace has one Canvas per decision, not the fixed-rate observations and actions a
policy learns from); so is one whose rate, cameras or image size do not fit the dataset's.
"""

from __future__ import annotations

import json
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from waa.export import lerobot_layout as layout
from waa.export.episodes import open_episodes
from waa.export.errors import ExportError
from waa.export.lerobot_stats import image_stats, sample_frames, vector_stats
from waa.export.lerobot_video import VideoConfig, VideoWriter, video_info
from waa.traces.reader import EpisodeTrace
from waa.traces.steps import StepStream, has_steps, read_steps


@dataclass(frozen=True)
class LeRobotExportConfig:
    """What ``waa export lerobot`` makes.

    Attributes:
        runs: Episode folders, or folders holding them.
        out: The dataset folder (must be empty or absent unless ``overwrite``).
        fps: Frames per second of the dataset (``None``: the recorded rate; must divide it).
        only_success: Keep only episodes the benchmark judged successful.
        overwrite: Replace a non-empty ``out``.
        video: Video encoder settings.
    """

    runs: list[str]
    out: str
    fps: int | None = None
    only_success: bool = False
    overwrite: bool = False
    video: VideoConfig = field(default_factory=VideoConfig)

    def __post_init__(self) -> None:
        if not self.runs:
            raise ExportError("give at least one run folder")
        if self.fps is not None and self.fps < 1:
            raise ExportError(f"--fps must be >= 1, got {self.fps}")


@dataclass
class LeRobotExportSummary:
    """What was written.

    Attributes:
        out: The dataset folder.
        episodes: Episodes written.
        frames: Frames written.
        fps: The dataset's rate.
        skipped: ``FOLDER: reason`` for every episode left out.
        bytes: Size of the dataset on disk.
    """

    out: Path
    episodes: int
    frames: int
    fps: int
    skipped: list[str]
    bytes: int


@dataclass
class _Episode:
    trace: EpisodeTrace
    stream: StepStream
    every: int


def _select(cfg: LeRobotExportConfig) -> tuple[list[_Episode], list[str], int]:
    """The episodes to write (each with its subsampling), the skipped ones with why, and the dataset fps."""
    chosen: list[_Episode] = []
    skipped: list[str] = []
    fps = cfg.fps
    first: StepStream | None = None
    for trace in open_episodes(cfg.runs):
        name = str(trace.folder)
        if cfg.only_success and trace.success is not True:
            skipped.append(f"{name}: not a successful episode (--only-success)")
            continue
        if not has_steps(trace.files):
            skipped.append(f"{name}: no control-rate stream (steps/); record episodes with --record-steps HZ")
            continue
        stream = read_steps(trace.files)
        h = stream.header
        if first is None:
            first = stream
            fps = fps or int(round(h.hz))
        every = h.hz / fps
        if abs(every - round(every)) > 1e-9 or every < 1:
            skipped.append(f"{name}: recorded at {h.hz:g} Hz, which {fps} fps does not divide")
            continue
        if (h.cameras, h.size) != (first.header.cameras, first.header.size):
            skipped.append(
                f"{name}: cameras {h.cameras} at {h.size} px differ from the dataset's "
                f"{first.header.cameras} at {first.header.size} px"
            )
            continue
        chosen.append(_Episode(trace, stream, int(round(every))))
    if not chosen:
        why = "; ".join(skipped) if skipped else "no episodes"
        raise ExportError(f"nothing to export: {why}")
    return chosen, skipped, int(fps or 1)


def _prepare_out(cfg: LeRobotExportConfig) -> Path:
    out = Path(cfg.out)
    if out.exists() and any(out.iterdir()):
        if not cfg.overwrite:
            raise ExportError(f"{out} is not empty; pass --overwrite to replace it")
        shutil.rmtree(out)
    out.mkdir(parents=True, exist_ok=True)
    return out


def _frames(ep: _Episode) -> dict[str, NDArray[Any]]:
    """The frame columns of one episode (subsampled to the dataset's rate)."""
    a = {k: v[:: ep.every] for k, v in ep.stream.arrays.items()}
    n = len(a["t"])
    gripper = np.where(a["gripper_closed"], 1.0, -1.0)
    done = np.zeros(n, dtype=bool)
    done[-1] = True
    return {
        "observation.state": np.column_stack([a["joint_positions"], a["gripper_opening"]]).astype(np.float32),
        "observation.ee_pose": np.column_stack([a["tcp_position"], a["tcp_quat_xyzw"]]).astype(np.float32),
        "action": np.column_stack([a["joint_target"], gripper]).astype(np.float32),
        "next.done": done,
    }


def export_lerobot(cfg: LeRobotExportConfig) -> LeRobotExportSummary:
    """Write the dataset (see the module docstring).

    Raises:
        ExportError: Nothing to export, ``out`` in the way, or the export extra missing.
        RecordedDataError: A recorded file refused on reading (``FILE: reason``).
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    episodes, skipped, fps = _select(cfg)
    out = _prepare_out(cfg)
    cameras, size = episodes[0].stream.header.cameras, episodes[0].stream.header.size
    keys = [layout.video_key(c) for c in cameras]
    tasks: dict[str, int] = {}
    columns: dict[str, list[NDArray[Any]]] = {}
    rows: list[dict[str, Any]] = []
    samples: dict[str, list[NDArray[np.uint8]]] = {k: [] for k in keys}
    writers = {
        k: VideoWriter(out / layout.VIDEO_PATH.format(video_key=k, chunk_index=0, file_index=0), fps, size, cfg.video)
        for k in keys
    }
    total = 0
    try:
        for i, ep in enumerate(episodes):
            frames = _frames(ep)
            n = len(frames["action"])
            task = str(ep.trace.episode.get("instruction") or ep.trace.episode.get("task") or "")
            task_index = tasks.setdefault(task, len(tasks))
            frames |= {
                "timestamp": (np.arange(n) / fps).astype(np.float32),
                "frame_index": np.arange(n, dtype=np.int64),
                "episode_index": np.full(n, i, dtype=np.int64),
                "index": np.arange(total, total + n, dtype=np.int64),
                "task_index": np.full(n, task_index, dtype=np.int64),
            }
            for k, v in frames.items():
                columns.setdefault(k, []).append(v)
            row = _episode_row(ep, i, task, n, total, fps, frames)
            for cam, key in zip(cameras, keys, strict=True):
                start = writers[key].frames
                images = list(ep.stream.frames(cam))[:: ep.every]
                for rgb in images:
                    writers[key].add(rgb)
                sample = sample_frames(images)
                samples[key].append(sample)
                row |= _video_columns(key, start, n, fps)
                row |= _flat_stats(key, image_stats(sample, n))
            rows.append(row)
            total += n
    finally:
        for w in writers.values():
            w.close()
    data = {k: np.concatenate(v) for k, v in columns.items()}
    _write_parquet(pa, pq, out / layout.DATA_PATH.format(chunk_index=0, file_index=0), data)
    episodes_path = out / layout.EPISODES_PATH.format(chunk_index=0, file_index=0)
    pq.write_table(pa.Table.from_pylist(rows), _mkparent(episodes_path))
    _write_tasks(out / layout.TASKS_PATH, tasks)
    infos = {k: video_info(w.path) for k, w in writers.items()}
    stats = {k: vector_stats(v) for k, v in data.items()}
    stats |= {k: image_stats(np.concatenate(samples[k]), total) for k in keys}
    feats = layout.features(cameras, size, infos)
    _write_json(out / layout.STATS_PATH, stats)
    _write_json(out / layout.INFO_PATH, layout.info(fps, feats, len(episodes), total, len(tasks), bool(keys)))
    _write_card(out, fps, len(episodes), total, skipped)
    size_bytes = sum(p.stat().st_size for p in out.rglob("*") if p.is_file())
    return LeRobotExportSummary(out, len(episodes), total, fps, skipped, size_bytes)


def _episode_row(
    ep: _Episode, i: int, task: str, n: int, start: int, fps: int, frames: dict[str, NDArray[Any]]
) -> dict[str, Any]:
    e = ep.trace.episode
    row: dict[str, Any] = {
        "episode_index": i,
        "tasks": [task],
        "length": n,
        "data/chunk_index": 0,
        "data/file_index": 0,
        "dataset_from_index": start,
        "dataset_to_index": start + n,
        "meta/episodes/chunk_index": 0,
        "meta/episodes/file_index": 0,
        "success": ep.trace.success is True,
        "waa/task": str(e.get("task", "")),
        "waa/init_index": int(e.get("init_index", 0) or 0),
        "waa/episode": ep.trace.folder.name,
        "waa/recorded_hz": float(ep.stream.header.hz),
    }
    for k, v in frames.items():
        row |= _flat_stats(k, vector_stats(v))
    return row


def _video_columns(key: str, start_frame: int, n: int, fps: int) -> dict[str, Any]:
    """Where an episode's frames lie in its camera's file (lerobot seeks ``from_timestamp + timestamp``)."""
    return {
        f"videos/{key}/chunk_index": 0,
        f"videos/{key}/file_index": 0,
        f"videos/{key}/from_timestamp": start_frame / fps,
        f"videos/{key}/to_timestamp": (start_frame + n) / fps,
    }


def _flat_stats(key: str, stats: dict[str, Any]) -> dict[str, Any]:
    return {f"stats/{key}/{name}": value for name, value in stats.items()}


def _mkparent(path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    return path


def _write_parquet(pa: Any, pq: Any, path: Path, data: dict[str, NDArray[Any]]) -> None:
    """The frames table: vectors as fixed-size lists (``datasets``' ``List(length=D)``), scalars as values,
    with the ``huggingface`` schema note that ``datasets`` writes (so it loads without lerobot's features too)."""
    arrays, names, hf = [], [], {}
    for k, v in data.items():
        dtype = "bool" if v.dtype == bool else str(v.dtype)
        if v.ndim == 2:
            arrays.append(pa.FixedSizeListArray.from_arrays(pa.array(v.reshape(-1)), v.shape[1]))
            hf[k] = {"feature": {"dtype": dtype, "_type": "Value"}, "length": int(v.shape[1]), "_type": "List"}
        else:
            arrays.append(pa.array(v))
            hf[k] = {"dtype": dtype, "_type": "Value"}
        names.append(k)
    table = pa.Table.from_arrays(arrays, names=names)
    table = table.replace_schema_metadata({"huggingface": json.dumps({"info": {"features": hf}})})
    pq.write_table(table, _mkparent(path), compression="snappy")


def _write_tasks(path: Path, tasks: dict[str, int]) -> None:
    """``meta/tasks.parquet``: a frame indexed by the task string, written by pandas (as lerobot writes it)."""
    import pandas as pd

    pd.DataFrame({"task_index": list(tasks.values())}, index=list(tasks)).to_parquet(_mkparent(path))


def _write_json(path: Path, obj: Any) -> None:
    _mkparent(path).write_text(json.dumps(obj, indent=4, ensure_ascii=False, allow_nan=False))


def _write_card(out: Path, fps: int, episodes: int, frames: int, skipped: list[str]) -> None:
    text = (
        f"# waa episodes as a LeRobotDataset ({layout.CODEBASE_VERSION})\n\n"
        f"{episodes} episodes, {frames} frames at {fps} fps, written by `waa export lerobot`.\n\n"
        f"## Conventions\n\n{(layout.__doc__ or '').split('Conventions of the frames', 1)[-1].strip()}\n"
    )
    if skipped:
        text += "\n## Episodes left out\n\n" + "\n".join(f"- {s}" for s in skipped) + "\n"
    (out / "README.md").write_text(text)
