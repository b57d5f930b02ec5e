"""Tests for the ``waa`` command line (run as a real subprocess)."""

import json
import subprocess
import sys
from pathlib import Path

from PIL import Image

from waa.world.pointcloud import read_ply


def waa(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "waa.cli", *args], capture_output=True, text=True, timeout=300)


def test_tasks_lists_suite_with_instructions():
    """`waa tasks --suite` prints each task of the suite with its instruction."""
    r = waa("tasks", "--suite", "libero_pro/goal_swap")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.strip().splitlines()
    assert len(lines) == 10
    assert lines[0].startswith("libero_pro/goal_swap/0") and "drawer" in lines[0]


def test_unknown_task_exits_with_suggestions(tmp_path):
    """An unknown task exits 2 and names the closest valid tasks."""
    r = waa("snapshot", "robosuite/lfit", "--out", str(tmp_path))
    assert r.returncode == 2
    assert "robosuite/lift" in r.stderr


def test_bad_init_index_exits_with_range(tmp_path):
    """An out-of-range init index exits 2 and states the valid range."""
    r = waa("snapshot", "robosuite/lift", "--init", "99", "--out", str(tmp_path))
    assert r.returncode == 2
    assert "0..49" in r.stderr


def test_snapshot_writes_images_cloud_and_calibration(tmp_path):
    """`waa snapshot` writes a PNG per camera, a PLY cloud and the calibration JSON."""
    r = waa("snapshot", "robosuite/stack", "--init", "2", "--out", str(tmp_path), "--size", "96")
    assert r.returncode == 0, r.stderr
    meta = json.loads((tmp_path / "snapshot.json").read_text())
    assert meta["instruction"].startswith("stack")
    for name in meta["cameras"]:
        img = Image.open(Path(tmp_path) / f"{name}.png")
        assert img.size == (96, 96)
    assert {"agentview", "robot0_eye_in_hand"} <= set(meta["cameras"])
    cloud = read_ply(tmp_path / "scene.ply")
    assert len(cloud) == meta["point_cloud"]["points"] > 1000
