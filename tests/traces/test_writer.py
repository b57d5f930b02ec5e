"""Writing traces: round trip, durability of finished turns, refusal of misuse."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest

from tests.traces.fakes import fake_state, turn_kwargs
from waa.traces import EpisodeTrace, EpisodeWriter, TraceWarning, TraceWriteError


def test_round_trip(tmp_path, info):
    """Every field written comes back; Canvas pixels and simulator states are exact."""
    w = EpisodeWriter(tmp_path / "ep", info)
    w.note_backend("grounding", "sim", privileged=True)
    for i in (1, 2, 3):
        w.record_turn(**turn_kwargs(i))
    w.finish(success=True, agent_success=True, terminated_by="finish_task")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a clean trace reads without warnings
        trace = EpisodeTrace.open(tmp_path / "ep")
    assert trace.status == "finished" and trace.success is True and len(trace) == 3
    ep = trace.episode
    assert (
        ep["privileged"] is True
        and {"role": "grounding", "name": "sim", "privileged": True, "detail": {}} in (ep["backends"])
    )
    assert ep["n_turns"] == 3 and ep["usage"] == {"prompt_tokens": 300, "completion_tokens": 30}
    assert ep["timings"]["phase_totals_s"] == {"observe_s": 0.6, "tool_s": 1.5}
    t2 = trace.turn(2)
    assert t2.call == {
        "name": "rotate_tcp_delta",
        "arguments": {"angle_deg": 5.0},
        "raw_arguments": '{"angle_deg": 5}',
        "class": "execution",
        "error": None,
        "status": None,
        "traceback": None,
    }
    assert t2.feedback == {
        "ok": True,
        "message": "rotated 5 deg (turn 2)",
        "data": {"yaw": 0.2},
        "moved_robot": True,
    }
    assert t2.prompt.endswith("turn 2") and t2.pilot_output.startswith("OBSERVED")
    np.testing.assert_array_equal(np.asarray(trace.load_canvas(t2)), turn_kwargs(2)["canvas"])
    assert trace.load_state(t2) == fake_state(2)


def test_turns_file_stays_readable_text(tmp_path, info):
    """turns.jsonl holds one JSON object per line and refers to side files instead of inlining state."""
    w = EpisodeWriter(tmp_path, info)
    w.record_turn(**turn_kwargs(1))
    lines = (tmp_path / "turns.jsonl").read_text().splitlines()
    rec = json.loads(lines[0])
    assert len(lines) == 1 and rec["state"] == "states/turn_0001.npz" and rec["canvas"] == "canvas/turn_0001.png"
    assert "mujoco" not in lines[0]


def test_existing_episode_is_not_overwritten(tmp_path, info):
    """A folder that holds an episode is refused unless overwrite is asked for."""
    EpisodeWriter(tmp_path, info).close()
    with pytest.raises(TraceWriteError, match="already holds an episode"):
        EpisodeWriter(tmp_path, info)
    EpisodeWriter(tmp_path, info, overwrite=True).close()


def test_no_turns_after_finish(tmp_path, info):
    """A finished episode takes no more turns."""
    w = EpisodeWriter(tmp_path, info)
    w.finish(success=False, failure_reason="budget")
    with pytest.raises(TraceWriteError, match="is finished"):
        w.record_turn(**turn_kwargs(1))


def test_exception_marks_episode_crashed(tmp_path, info):
    """Leaving the writer's context with an exception records a crash and its cause."""
    with pytest.raises(RuntimeError, match="^simulator died$"), EpisodeWriter(tmp_path, info) as w:
        w.record_turn(**turn_kwargs(1))
        raise RuntimeError("simulator died")
    trace = EpisodeTrace.open(tmp_path)
    assert trace.status == "crashed" and trace.episode["failure_reason"] == "RuntimeError: simulator died"
    assert len(trace) == 1


_CHILD = textwrap.dedent(
    """
    import pathlib, sys, threading
    from tests.traces.fakes import turn_kwargs
    from waa.traces import EpisodeInfo, EpisodeWriter
    w = EpisodeWriter(sys.argv[1], EpisodeInfo("robosuite/lift", 0, "lift", {"name": "scripted"}))
    for i in (1, 2, 3):
        w.record_turn(**turn_kwargs(i))
    if sys.argv[2] == "partial":  # die in the middle of writing turn 4's line (the writer appends to the same file)
        with open(pathlib.Path(sys.argv[1]) / "turns.jsonl", "ab") as f:
            f.write(b'{"turn": 4, "started_at": 1.0, "prompt": "tur')
    print("ready", flush=True)
    threading.Event().wait()  # alive, the episode file open, until the test kills it
    """
)


@pytest.mark.parametrize("mode", ["clean", "partial"])
def test_killed_writer_keeps_finished_turns(tmp_path, mode):
    """A writer killed by SIGKILL leaves every finished turn readable; a partial last line is skipped."""
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    proc = subprocess.Popen(
        [sys.executable, "-c", _CHILD, str(tmp_path / "ep"), mode],
        cwd=root,
        stdout=subprocess.PIPE,
        env={**os.environ, "PYTHONPATH": root},
    )
    try:
        assert proc.stdout.readline().strip() == b"ready"
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert proc.returncode == -signal.SIGKILL
    if mode == "partial":
        with pytest.warns(TraceWarning, match="partial last line"):
            trace = EpisodeTrace.open(tmp_path / "ep")
    else:
        trace = EpisodeTrace.open(tmp_path / "ep")
    assert trace.status == "running" and [t.turn for t in trace] == [1, 2, 3]
    for t in trace:
        assert trace.load_state(t) == fake_state(t.turn)
        assert trace.load_canvas(t).size == (32, 24)


def test_overwrite_leaves_no_stale_files(tmp_path, info):
    """Overwriting an episode removes the old turns' images and states."""
    w = EpisodeWriter(tmp_path, info)
    for i in (1, 2):
        w.record_turn(**turn_kwargs(i))
    w.close()
    w = EpisodeWriter(tmp_path, info, overwrite=True)
    w.record_turn(**turn_kwargs(1))
    w.close()
    assert sorted(p.name for p in (tmp_path / "canvas").iterdir()) == ["turn_0001.png"]
    assert len(EpisodeTrace.open(tmp_path)) == 1
