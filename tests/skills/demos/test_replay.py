"""Demonstration files replayed in our world: robosuite's own collection format and LIBERO-layout files of our runs."""

import re
import shutil

import h5py
import numpy as np
import pytest
from PIL import Image

from waa.skills.demos import DemoError, read_hdf5, read_trace
from waa.skills.demos.boundary_canvas import boundary_frames
from waa.skills.segment import detect_events, segment


def _events(demo):
    return {(e.kind, tuple(e.objects)) for e in detect_events(demo)}


def test_a_robosuite_collection_file_is_replayed_in_its_own_scene(lift_replay):
    """robosuite's states + actions + model XML give the grasp, the touch, the lift and the support change."""
    demo = lift_replay
    assert demo.task == "robosuite/lift" and "Lift" in demo.replay["how"]
    assert demo.instruction == "lift the red cube"  # the file names no instruction: the task's
    found = _events(demo)
    assert {("gripper_close", ("cube",)), ("contact_start", ("cube",)), ("held_motion_start", ("cube",))} <= found
    lift = next(e for e in detect_events(demo) if e.kind == "support_change" and "on table -> on nothing" in e.detail)
    assert lift.objects == ["cube", "table"]
    assert all(e.privileged for e in detect_events(demo))
    assert (
        demo.frames[-1].privileged.object_positions["cube"][2]
        > demo.frames[0].privileged.object_positions["cube"][2] + 0.08
    ), "the cube was lifted"
    assert all(f.ee_position is not None and f.gripper_opening is not None for f in demo.frames)


def test_every_segment_boundary_has_a_canvas_with_its_calibration(lift_replay):
    """A Canvas (NOW, Contact views, wrist) per frame the segments cite, its calibration on the frame."""
    demo = lift_replay
    assert set(demo.canvases) == set(boundary_frames(segment(demo)))
    for t, c in demo.canvases.items():
        img = demo.load_image(t)
        assert img.shape == (c.calibration["height"], c.calibration["width"], 3)
        assert {p["name"] for p in c.calibration["panels"]} >= {"now", "contact_front", "contact_side"}
        assert demo.frame(t).calibration is c.calibration and demo.frame(t).image.endswith(f"{t:06d}.png")
    assert any("Canvas" in s for s in demo.privileged_sources)
    assert np.asarray(Image.fromarray(demo.load_image(max(demo.canvases)))).std() > 10, "a rendered scene"


def test_a_libero_layout_file_is_replayed_in_the_task_its_bddl_names(stove_replay, stove_file):
    """The BDDL file named in the attributes picks libero/90/20; every restored state is the one the run recorded."""
    demo = stove_replay
    assert demo.task == "libero/90/20" and demo.replay["how"] == "BDDL libero_90/KITCHEN_SCENE3_turn_on_the_stove.bddl"
    with h5py.File(stove_file) as h:
        ee = h["data/demo_0/obs/ee_pos"][()]
        fingers = h["data/demo_0/obs/gripper_states"][()]
    # the fingers are joint positions, exact; the live TCP came from the kinematics of the simulator's last
    # substep (a robosuite step does not recompute them after integrating), so it lags by up to a substep
    assert np.allclose([f.gripper_opening for f in demo.frames], fingers[:, 0] - fingers[:, 1], atol=2e-5)
    assert np.allclose([f.ee_position for f in demo.frames], ee, atol=1e-3)
    assert np.allclose(demo.frames[0].ee_position, ee[0], atol=2e-5)


def test_the_replay_finds_the_event_kinds_of_our_trace_of_the_same_run(stove_replay, stove_folder):
    """Our trace of the run and the replay of its control steps show the same kinds of change on the same things."""
    trace = read_trace(stove_folder / "_run")
    replayed = {(k, o) for k, o in _events(stove_replay)}
    assert {("gripper_close", ()), ("contact_start", ("flat_stove_1",))} <= replayed
    assert ("articulation_start", ("flat_stove_1_button",)) in replayed
    assert ("articulation_stop", ("flat_stove_1_button",)) in replayed
    assert {k for k, _ in _events(trace)} <= {k for k, _ in replayed}
    knob = [e for e in detect_events(stove_replay) if e.kind == "articulation_stop"][-1]
    assert knob.after > max(e.after for e in detect_events(stove_replay) if e.kind == "contact_start")


def test_a_file_no_world_of_ours_matches_says_which_and_why(robosuite_file, stove_file, tmp_path):
    """Another env or robot is refused in one line; a LIBERO task we lack is read from its observations, with a note."""
    door = shutil.copy(robosuite_file, tmp_path / "door.hdf5")
    with h5py.File(door, "a") as h:
        h["data"].attrs["env"] = "Door"
    with pytest.raises(DemoError, match=r"door.hdf5:data/demo_1 .*cannot be replayed: environment 'Door' has no world"):
        read_hdf5(door)
    sawyer = shutil.copy(robosuite_file, tmp_path / "sawyer.hdf5")
    with h5py.File(sawyer, "a") as h:
        h["data"].attrs["env_info"] = '{"env_name": "Lift", "robots": "Sawyer"}'
    with pytest.raises(DemoError, match="recorded with robot Sawyer; our robosuite/lift runs a Panda"):
        read_hdf5(sawyer)
    (tmp_path / "libero_99").mkdir()
    other = shutil.copy(stove_file, tmp_path / "libero_99" / "SOME_SCENE_do_something_demo.hdf5")
    with h5py.File(other, "a") as h:
        h["data"].attrs["bddl_file_name"] = "libero/libero/bddl_files/libero_99/SOME_SCENE_do_something.bddl"
        h["data"].attrs["env_args"] = "{}"
    (demo,) = read_hdf5(other, canvas=False)
    assert demo.replay is None and demo.task is None
    (note,) = demo.notes
    want = "not replayed: LIBERO task libero/libero/bddl_files/libero_99/SOME_SCENE_do_something.bddl is in none"
    assert note.startswith(want) and "libero_90" in note and note.endswith("read from its observations")
    assert not any(e.privileged for e in detect_events(demo))


def test_states_that_do_not_fit_the_world_are_refused(robosuite_file, tmp_path):
    """A state of another length (another scene or robot) is refused naming the demonstration and the sizes."""
    cut = shutil.copy(robosuite_file, tmp_path / "cut.hdf5")
    with h5py.File(cut, "a") as h:
        states = h["data/demo_1/states"][()]
        del h["data/demo_1/states"]
        h["data/demo_1/states"] = states[:, :-2]
    with pytest.raises(DemoError, match=r"cut.hdf5:data/demo_1: state 0 does not fit our robosuite/lift world: .*30"):
        read_hdf5(cut, canvas=False)


def test_states_alone_need_a_replay(robosuite_file):
    """Without restoring, a file of states and actions only has nothing to read: the refusal says so."""
    with pytest.raises(DemoError, match="keeps simulator states but no observations.*restoring states is off"):
        read_hdf5(robosuite_file, restore=False)


def test_a_file_recorded_on_another_machine_replays_on_ours(robosuite_file, tmp_path, lift_replay):
    """Asset paths of another installation are re-pointed to ours; the replay finds the same changes."""
    moved = shutil.copy(robosuite_file, tmp_path / "moved.hdf5")
    with h5py.File(moved, "a") as h:
        xml = h["data/demo_1"].attrs["model_file"]
        h["data/demo_1"].attrs["model_file"] = re.sub(r'file="[^"]*/site-packages/', 'file="/home/x/py/', xml)
    (demo,) = read_hdf5(moved, canvas=False)
    assert demo.task == "robosuite/lift"
    assert [(e.kind, e.frame) for e in detect_events(demo)] == [(e.kind, e.frame) for e in detect_events(lift_replay)]


def test_an_oversized_model_is_refused_before_it_is_read(robosuite_file, tmp_path):
    """A model_file attribute over the size limit is refused from its stored size, naming the demonstration."""
    big = tmp_path / "big.hdf5"
    with h5py.File(robosuite_file) as src, h5py.File(big, "w", libver="latest") as dst:
        src.copy("data", dst)
        dst["data/demo_1"].attrs["model_file"] = "<mujoco/>" + " " * (9 << 20)
    with pytest.raises(DemoError, match=r"big.hdf5:data/demo_1: attribute 'model_file' has \d+ bytes, over the limit"):
        read_hdf5(big, canvas=False)
