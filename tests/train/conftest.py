"""Fixtures of the training tests: one real scripted lift episode, a tiny model, their export."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")
pytest.importorskip("trl", reason="the [train] extra is not installed")


def run_waa(*args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    """The real `waa` command in a child process."""
    return subprocess.run(
        [sys.executable, "-m", "waa.cli", *args], capture_output=True, text=True, timeout=timeout, check=False
    )


@pytest.fixture(scope="session")
def lift_run(tmp_path_factory) -> Path:
    """A successful scripted robosuite/lift episode (real simulator, real trace)."""
    out = tmp_path_factory.mktemp("lift") / "run"
    r = run_waa("run", "robosuite/lift", "--out", str(out))
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    return out


@pytest.fixture(scope="session")
def tiny_model(tmp_path_factory) -> Path:
    """A tiny random Qwen2.5-VL folder."""
    from waa.train.tiny import build_tiny_model

    return build_tiny_model(tmp_path_factory.mktemp("tiny") / "qwen2_5_vl")


@pytest.fixture(scope="session")
def dataset(lift_run, tiny_model, tmp_path_factory) -> Path:
    """The export of the lift episode, token lengths counted with the tiny model's processor."""
    from waa.train.export import ExportConfig, export

    out = tmp_path_factory.mktemp("dataset") / "ds"
    export(ExportConfig(runs=[str(lift_run)], out=str(out), processor=str(tiny_model)))
    return out
