"""`waa skills segment | learn | history | diff` through the real `waa` command line."""

import json

from tests.agents.openai_server import FakeOpenAI
from tests.skills.demo_files import CLOSE_AT, libero_file
from tests.skills.evolution.scripted import ACCEPT, Script, candidate, proposal, revise
from waa.cli import main
from waa.skills.history import versions

FRAMES = [CLOSE_AT - 1, CLOSE_AT]


def test_segment_prints_a_line_per_segment_and_writes_json(stack_trace, tmp_path, capsys):
    """One printed line per segment (frame range, events, objects) and the same segments in the JSON."""
    out = tmp_path / "segments.json"
    assert main(["skills", "segment", str(stack_trace), "--out", str(out), "--no-restore"]) == 0
    lines = [ln for ln in capsys.readouterr().out.splitlines() if ln.strip().startswith("segment ")]
    record = json.loads(out.read_text())
    assert len(lines) == len(record["segments"]) >= 2
    for ln, seg in zip(lines, record["segments"], strict=True):
        span = f"{seg['start']}-{seg['end']}" if seg["start"] != seg["end"] else str(seg["start"])
        assert f"frames {span}" in ln and seg["label"] in ln
    grasp = next(s for s in record["segments"] if "gripper_close" in s["label"])
    assert not grasp["privileged"] and "close_gripper" in grasp["actions"]
    assert record["demonstration"]["name"] == stack_trace.name


def test_learn_history_and_diff(tmp_path, capsys):
    """Learn from an HDF5 file into a library started from seed; history and diff show the accepted edit."""
    demo = libero_file(tmp_path / "stove.hdf5", n_demos=1)
    lib = tmp_path / "evolved"
    script = Script(
        learner=[{"candidates": [candidate(FRAMES)]}],
        editor=[proposal(FRAMES), proposal(FRAMES)],
        reviewer=[revise("name the activation signal"), ACCEPT],
    )
    with FakeOpenAI(script) as srv:
        argv = ["skills", "learn", "--demos", str(demo), "--library", str(lib), "--from", "seed"]
        argv += ["--model", "m1", "--reviewer-model", "m2", "--base-url", srv.base_url]
        assert main(argv) == 0
    out = capsys.readouterr().out
    assert "[1/1] stove.hdf5#demo_0 (demonstration)" in out and "added 1" in out
    assert "1 demonstrations: added 1, revised 0, retired 0, deferred 0" in out and "v1 -> v2" in out
    assert versions(lib)[-1].edit["models"]["reviewer"] == "m2"
    assert main(["skills", "history", "--library", str(lib), "-v"]) == 0
    hist = capsys.readouterr().out
    assert "base library" in hist and "add     release_on_stack" in hist and "round 1: revise" in hist
    assert main(["skills", "diff", "1", "2", "--library", str(lib)]) == 0
    assert "+name: release_on_stack" in capsys.readouterr().out
    assert main(["skills", "diff", "1", "9", "--library", str(lib)]) == 2
    assert "no version '9'" in capsys.readouterr().err


def test_learn_needs_an_existing_library_or_from(tmp_path, capsys):
    """Without --from, a missing library is an actionable error (exit 2), nothing created."""
    argv = ["skills", "learn", "--demos", str(tmp_path), "--library", str(tmp_path / "x"), "--model", "m"]
    assert main(argv) == 2
    assert "pass --from seed" in capsys.readouterr().err and not (tmp_path / "x").exists()
