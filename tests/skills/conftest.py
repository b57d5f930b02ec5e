"""Shared fixtures of the skills tests: one real scripted robosuite/stack episode per test session."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def stack_trace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A scripted-expert ``robosuite/stack`` episode (init 2) recorded by ``waa run`` (~30-40 s)."""
    out = tmp_path_factory.mktemp("stack") / "episode"
    waa = Path(sys.executable).parent / "waa"
    proc = subprocess.run(
        [str(waa), "run", "robosuite/stack", "--init", "2", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    return out


@pytest.fixture(scope="session")
def stack_demo(stack_trace: Path):
    """The stack episode read as a demonstration with its states restored (one world build per session)."""
    from waa.skills.demos import read_trace

    return read_trace(stack_trace)
