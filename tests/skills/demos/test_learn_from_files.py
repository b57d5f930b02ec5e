"""`waa skills segment` and `waa skills learn --dry-run` on demonstration files, through the real command line."""

import json
import shutil
from pathlib import Path

import h5py

from waa.cli import main


def test_segment_writes_privileged_events_and_a_canvas_per_boundary(robosuite_file, tmp_path, capsys):
    """The segments file flags the replay's events privileged and names a Canvas (PNG + calibration) per boundary."""
    out = tmp_path / "lift.segments.json"
    assert main(["skills", "segment", str(robosuite_file), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "replayed in our robosuite/lift world (environment Lift with a Panda)" in printed
    record = json.loads(out.read_text())
    demo = record["demonstration"]
    assert demo["task"] == "robosuite/lift" and demo["replay"]["task"] == "robosuite/lift"
    assert any("replay" in s for s in demo["privileged_sources"])
    events = [e for s in record["segments"] for e in s["events"]]
    assert events and all(e["privileged"] for e in events)
    assert all(s["privileged"] for s in record["segments"] if s["events"])
    cited = {f for s in record["segments"] for f in s["frames"]}
    assert {int(k) for k in demo["canvases"]} >= cited
    for rel in demo["canvases"].values():
        png = out.parent / rel
        assert png.is_file() and json.loads(png.with_suffix(".json").read_text())["panels"]


def _two_demo_folder(stove_file: Path, tmp_path: Path) -> Path:
    """A LIBERO-90 folder whose file holds the run twice (demo_0, demo_1)."""
    folder = tmp_path / "libero_90"
    folder.mkdir()
    path = shutil.copy(stove_file, folder / stove_file.name)
    with h5py.File(path, "a") as h:
        h.copy(h["data/demo_0"], h["data"], "demo_1")
    return folder


def test_learn_dry_run_lists_one_demonstration_per_task_without_a_model(stove_file, tmp_path, capsys, monkeypatch):
    """From a LIBERO-90 folder: task, file, demo and the events found; one demo per task unless asked for more."""
    for env in ("WAA_MODEL", "WAA_BASE_URL"):
        monkeypatch.delenv(env, raising=False)
    folder = _two_demo_folder(stove_file, tmp_path)
    assert main(["skills", "learn", "--demos", str(folder), "--dry-run"]) == 0
    out = capsys.readouterr().out
    first = f"[1/1] libero/90/20  {folder / stove_file.name} demo_0 (demonstration): "
    assert first in out and "replayed in our libero/90/20 world" in out and "demo_1" not in out
    assert "articulation_start  flat_stove_1_button" in out and "contact_start       flat_stove_1" in out
    assert out.strip().splitlines()[-1].startswith("dry run: 1 demonstrations of 1 tasks would be learned from")
    assert main(["skills", "learn", "--demos", str(folder), "--dry-run", "--demos-per-task", "all"]) == 0
    out = capsys.readouterr().out
    assert "[2/2] libero/90/20" in out and " demo_1 (demonstration)" in out
    assert not any(tmp_path.glob("**/skills.yaml")), "no library was touched"


def test_learn_needs_a_library_unless_dry_run(stove_file, tmp_path, capsys):
    """Without --library and without --dry-run: one error line, nothing read."""
    assert main(["skills", "learn", "--demos", str(stove_file), "--model", "m"]) == 2
    assert "--library is required (unless --dry-run)" in capsys.readouterr().err


def test_learn_from_a_replayed_file_shows_the_learner_its_boundary_canvases(robosuite_file, tmp_path, capsys):
    """The Learner gets the replay's privileged events and Canvas images; a reference crops a Contact panel."""
    from tests.agents.openai_server import FakeOpenAI
    from tests.skills.evolution.scripted import ACCEPT, Script, candidate, proposal
    from waa.skills.history import versions

    frames = [59, 60]  # the frames either side of the close command (segment boundaries)
    script = Script(
        learner=[{"candidates": [candidate(frames)]}],
        editor=[proposal(frames, panel="contact_front")],
        reviewer=[ACCEPT],
    )
    lib = tmp_path / "evolved"
    with FakeOpenAI(script) as srv:
        argv = ["skills", "learn", "--demos", str(robosuite_file), "--library", str(lib), "--from", "seed"]
        assert main([*argv, "--model", "m", "--base-url", srv.base_url]) == 0
    assert "[1/1] demo.hdf5#demo_1 (demonstration): 105 frames" in capsys.readouterr().out
    (request,) = script.requests["learner"]
    content = request["messages"][1]["content"]
    text = "\n".join(p["text"] for p in content if p["type"] == "text")
    assert "gripper_close between frames 59 and 60: closed on cube" in text and "[privileged" in text
    assert sum(p["type"] == "image_url" for p in content) >= 2 and "FRAME 59:" in text
    edit = versions(lib)[-1].edit
    (ref,) = (lib / "release_on_stack" / "states" / "resting_on_base").glob("*.json")
    calib = json.loads(ref.read_text())
    assert edit["demonstration"] == "demo.hdf5#demo_1" and calib["panel"] == "contact_front"
    assert calib["camera"] is not None and calib["source"]["frame"] == 60
