"""The exported dataset loaded by lerobot itself (slow: builds lerobot a venv of its own on first run).

lerobot pins torch<2.11, datasets<5 and more, so it never goes into waa's venv: the test builds
``.waa/lerobot-venv`` (or ``$WAA_LEROBOT_VENV``) with ``pip install lerobot==0.4.4`` — about 1.1 GB and a few
minutes the first time — and runs ``lerobot_check.py`` there: ``LeRobotDataset(root=...)`` and every frame
iterated, each decoded video frame compared with the recorded one.
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from waa.export.lerobot import LeRobotExportConfig, export_lerobot
from waa.export.lerobot_layout import video_key
from waa.traces.reader import EpisodeTrace
from waa.traces.steps import read_steps

# the first run builds lerobot a venv (pip, bounded at 3600 s), then the check runs (bounded at 1800 s)
pytestmark = [pytest.mark.slow, pytest.mark.timeout(6000)]

LEROBOT = "lerobot==0.4.4"
CHECK = Path(__file__).with_name("lerobot_check.py")


def lerobot_python() -> Path:
    """The python of a venv with lerobot, built when missing."""
    venv = Path(os.environ.get("WAA_LEROBOT_VENV", Path(__file__).resolve().parents[2] / ".waa" / "lerobot-venv"))
    py = venv / "bin" / "python"
    if not (py.exists() and subprocess.run([py, "-c", "import lerobot"], capture_output=True).returncode == 0):
        base = shutil.which("python3.11") or sys.executable
        subprocess.run([base, "-m", "venv", "--clear", str(venv)], check=True)
        subprocess.run([py, "-m", "pip", "install", "-q", LEROBOT], check=True, timeout=3600)
    return py


def test_lerobot_loads_and_iterates_the_export(recorded_lift, tmp_path):
    """Two episodes (the second one's video segment starts mid-file): every frame loads, decodes and matches."""
    second = tmp_path / "lift_again"
    shutil.copytree(recorded_lift[0], second)
    out = tmp_path / "ds"
    export_lerobot(LeRobotExportConfig(runs=[str(recorded_lift[0]), str(second)], out=str(out)))
    stream = read_steps(EpisodeTrace.open(recorded_lift[0]).files)
    expected = {video_key(c): np.stack(list(stream.frames(c))) for c in stream.header.cameras}
    np.savez(tmp_path / "expected.npz", **expected)
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "HF_DATASETS_OFFLINE": "1", "HF_HOME": str(tmp_path / "hf")}
    # torchcodec (lerobot's default decoder) needs FFmpeg's shared libraries on the system; PyAV brings its own
    run = subprocess.run(
        [lerobot_python(), CHECK, out, tmp_path / "expected.npz", "pyav"],
        capture_output=True,
        text=True,
        env=env,
        timeout=1800,
    )
    assert run.returncode == 0, run.stderr[-3000:]
    got = json.loads(run.stdout.strip().splitlines()[-1])
    n = len(stream)
    assert got["lerobot"] == "0.4.4" and got["frames"] == 2 * n and got["episodes"] == 2
    assert got["per_episode"] == {"0": n, "1": n} and got["done"] == 2
    assert got["tasks"] == ["lift the red cube"] and got["fps"] == 20
    assert got["worst_mean_abs_diff"] < 12, got
