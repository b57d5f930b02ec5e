"""End-to-end episodes: `waa run` with the scripted pilot, its trace, and a killed run."""

import json
import os
import re
import signal
import subprocess
import sys

import numpy as np

from tests.output import read_rest, read_until
from waa.traces import EpisodeTrace

TURN_LINE = re.compile(r"^\s*turn\s+(\d+)\s")


def waa_run(*args: str, **kw) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "waa.cli", "run", *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        **kw,
    )


def test_waa_run_lift_succeeds_and_trace_reads_back(tmp_path):
    """`waa run robosuite/lift --pilot scripted` succeeds by the benchmark's check; every turn reads back."""
    proc = waa_run("robosuite/lift", "--init", "4", "--pilot", "scripted", "--out", str(tmp_path))
    out, _ = proc.communicate(timeout=600)
    assert proc.returncode == 0, out
    assert "SUCCESS" in out and "turn  1" in out
    trace = EpisodeTrace.open(tmp_path)
    assert trace.success is True and trace.status == "finished"
    ep = json.loads((tmp_path / "episode.json").read_text())
    assert ep["privileged"] is True  # sim grounding + planning scene are recorded
    assert any(b["name"] == "sim" and b["privileged"] for b in ep["backends"])
    assert len(trace) >= 4
    for t in trace:
        assert t.call["name"] and t.feedback["message"]
        img = trace.load_canvas(t)
        assert img is not None and img.size[0] > 300
        state = trace.load_state(t)
        assert state is not None and len(state["mujoco"]) > 10
    names = [t.call["name"] for t in trace]
    assert "execute_action" in names and "close_gripper" in names
    assert (tmp_path / "report.html").read_text().count("<img") >= len(trace)


def test_killed_run_keeps_every_finished_turn(tmp_path):
    """SIGKILL in the middle of an episode leaves every turn the run announced readable, and the episode unfinished."""
    proc = waa_run("robosuite/stack", "--init", "0", "--out", str(tmp_path), start_new_session=True)
    try:
        said = read_until(proc, r"^\s*turn\s+3\s")  # printed once turn 3 is in the trace
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
    said += read_rest(proc).splitlines()  # a turn announced between our read and the kill counts too
    assert proc.returncode == -signal.SIGKILL
    announced = [int(m.group(1)) for m in (TURN_LINE.match(s) for s in said) if m]
    assert announced[:3] == [1, 2, 3], said
    trace = EpisodeTrace.open(tmp_path)
    recorded = [t.turn for t in trace]
    # every announced turn is there; at most one more was recorded in the instant before the kill
    assert recorded[: len(announced)] == announced and len(recorded) - len(announced) in (0, 1), recorded
    assert trace.status == "running"  # never finished: no outcome was invented
    for t in trace:
        assert np.asarray(trace.load_canvas(t)).ndim == 3
