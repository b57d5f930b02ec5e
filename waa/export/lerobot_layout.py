"""The LeRobotDataset v3.0 layout and what waa puts in it (features, conventions, ``meta/info.json``).

Layout (as lerobot 0.4's ``lerobot.datasets.utils`` defines it)::

    meta/info.json                                  codebase_version "v3.0", fps, features, paths, totals
    meta/stats.json                                 per feature: min, max, mean, std, count, q01..q99
    meta/tasks.parquet                              task string (the index) -> task_index
    meta/episodes/chunk-000/file-000.parquet        one row per episode: length, tasks, where its rows
                                                    and video segments lie, its stats, its success
    data/chunk-000/file-000.parquet                 one row per frame
    videos/<video key>/chunk-000/file-000.mp4       every episode's frames of that camera, back to back

Conventions of the frames (all from the control-rate stream of ``--record-steps``, :mod:`waa.traces.steps`):

* ``observation.state`` (8): the 7 arm joint angles (rad, absolute) and the gripper opening (m,
  distance between the finger pads).
* ``observation.ee_pose`` (7): the TCP (finger-pad midpoint) position (m) and orientation
  quaternion (x, y, z, w), in the robot base frame, absolute.
* ``action`` (8): the commanded arm joint-position targets of the step (rad, absolute — not a
  delta) and the gripper command (-1 open, +1 close), chosen in the state of the same frame.
* ``observation.images.<camera>``: RGB video; ``agentview`` is the scene camera, ``wrist`` the
  camera in the hand (robosuite's ``robot0_eye_in_hand``).
* ``timestamp`` = ``frame_index / fps`` (sim time since the episode's first recorded step, which
  runs only while the robot executes); ``next.done`` marks each episode's last frame.
* The task is the episode's language instruction; the episodes table adds ``success`` (the
  benchmark's verdict) and ``waa/task``, ``waa/init_index``, ``waa/episode`` (where it came from).
"""

from __future__ import annotations

from typing import Any

#: The dataset format version written into ``meta/info.json`` (lerobot's ``CODEBASE_VERSION``).
CODEBASE_VERSION = "v3.0"
CHUNK_FILE = "chunk-{chunk_index:03d}/file-{file_index:03d}"
DATA_PATH = "data/" + CHUNK_FILE + ".parquet"
VIDEO_PATH = "videos/{video_key}/" + CHUNK_FILE + ".mp4"
EPISODES_PATH = "meta/episodes/" + CHUNK_FILE + ".parquet"
INFO_PATH = "meta/info.json"
STATS_PATH = "meta/stats.json"
TASKS_PATH = "meta/tasks.parquet"
ROBOT_TYPE = "panda"

#: Scene camera name -> the name of its video in the dataset.
CAMERA_KEYS = {"agentview": "agentview", "robot0_eye_in_hand": "wrist"}

JOINTS = [f"joint_{i}" for i in range(1, 8)]
STATE_NAMES = [*JOINTS, "gripper_opening"]
EE_POSE_NAMES = ["x", "y", "z", "qx", "qy", "qz", "qw"]
ACTION_NAMES = [f"{j}_target" for j in JOINTS] + ["gripper_command"]

#: The columns every LeRobot dataset has (lerobot's ``DEFAULT_FEATURES``).
DEFAULT_FEATURES: dict[str, dict[str, Any]] = {
    "timestamp": {"dtype": "float32", "shape": [1], "names": None},
    "frame_index": {"dtype": "int64", "shape": [1], "names": None},
    "episode_index": {"dtype": "int64", "shape": [1], "names": None},
    "index": {"dtype": "int64", "shape": [1], "names": None},
    "task_index": {"dtype": "int64", "shape": [1], "names": None},
}


def video_key(camera: str) -> str:
    """The dataset key of a recorded camera's video."""
    return f"observation.images.{CAMERA_KEYS.get(camera, camera)}"


def features(cameras: list[str], size: int, video_info: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """The ``features`` of ``meta/info.json``: what every column and video is."""
    out: dict[str, dict[str, Any]] = {
        "observation.state": {"dtype": "float32", "shape": [len(STATE_NAMES)], "names": STATE_NAMES},
        "observation.ee_pose": {"dtype": "float32", "shape": [len(EE_POSE_NAMES)], "names": EE_POSE_NAMES},
        "action": {"dtype": "float32", "shape": [len(ACTION_NAMES)], "names": ACTION_NAMES},
        "next.done": {"dtype": "bool", "shape": [1], "names": None},
    }
    for cam in cameras:
        key = video_key(cam)
        out[key] = {
            "dtype": "video",
            "shape": [size, size, 3],
            "names": ["height", "width", "channels"],
            "info": video_info[key],
        }
    return {**out, **DEFAULT_FEATURES}


def info(
    fps: int, feats: dict[str, dict[str, Any]], episodes: int, frames: int, tasks: int, has_video: bool
) -> dict[str, Any]:
    """``meta/info.json``."""
    return {
        "codebase_version": CODEBASE_VERSION,
        "robot_type": ROBOT_TYPE,
        "total_episodes": episodes,
        "total_frames": frames,
        "total_tasks": tasks,
        "chunks_size": 1000,
        "data_files_size_in_mb": 100,
        "video_files_size_in_mb": 200,
        "fps": fps,
        "splits": {"train": f"0:{episodes}"},
        "data_path": DATA_PATH,
        "video_path": VIDEO_PATH if has_video else None,
        "features": feats,
    }
