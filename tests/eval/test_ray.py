"""The Ray path on a local one-node Ray instance (`--ray-address local`).

Slow (Ray's own start-up is tens of seconds on two cores); run with
``.venv/bin/python -m pytest -m slow tests/eval/test_ray.py``. Needs ``pip install 'waa[ray]'``.
"""

import subprocess
import sys

import pytest

from waa.eval import read_rows

pytest.importorskip("ray")


@pytest.mark.slow
@pytest.mark.timeout(1200)  # Ray's start-up, then the run itself bounded at 900 s
def test_eval_on_local_ray_brings_back_rows_and_episode_folders(tmp_path):
    """Two episodes as Ray tasks: rows recorded and each episode folder unpacked into the run folder."""
    out = tmp_path / "ray_run"
    cmd = [sys.executable, "-m", "waa.cli", "eval", "--tasks", "robosuite/lift", "--episodes", "2", "--max-turns", "1"]
    cmd += ["--ray-address", "local", "--workers", "2", "--no-bar", "--out", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    rows = read_rows(out)
    assert len(rows) == 2 and all(r.status == "finished" and r.turns == 1 for r in rows)
    for r in rows:
        assert (out / r.folder / "episode.json").exists() and (out / r.folder / "report.html").exists()
        assert (out / r.folder / "worker.log").exists()
    assert "Ray at local" in proc.stdout
