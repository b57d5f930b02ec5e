"""Control-rate recording in a real episode: what it writes, and that it changes nothing else."""

import json

import numpy as np
import pytest

from tests.lift_episodes import HZ, run_lift
from waa.config_codec import ConfigError
from waa.episode.config import EpisodeConfig
from waa.traces.reader import EpisodeTrace
from waa.traces.steps import has_steps, read_steps


def _turns(folder):
    return [json.loads(line) for line in (folder / "turns.jsonl").read_text().splitlines()]


def test_recording_leaves_the_episode_unchanged(recorded_lift, plain_lift):
    """The same scripted episode with and without --record-steps: same calls, feedback, result and final state."""
    (rec, r1), (plain, r2) = recorded_lift, plain_lift
    a, b = _turns(rec), _turns(plain)
    assert [t["call"] for t in a] == [t["call"] for t in b]
    assert [t["feedback"] for t in a] == [t["feedback"] for t in b]
    assert (r1.success, r1.turns, r1.physical_ops, r1.terminated_by) == (
        r2.success,
        r2.turns,
        r2.physical_ops,
        r2.terminated_by,
    )
    final = [np.load(f / "states/final.npz")["mujoco"] for f in (rec, plain)]
    assert np.array_equal(final[0], final[1])
    assert has_steps(EpisodeTrace.open(rec).files) and not (plain / "steps").exists()


def test_stream_is_at_a_fixed_sim_rate_during_executions(recorded_lift):
    """Samples are 1/HZ apart in sim time, tagged with the executing turns, with images of the asked size."""
    folder, _ = recorded_lift
    trace = EpisodeTrace.open(folder)
    s = read_steps(trace.files)
    assert s.header.hz == HZ and s.header.size == 128
    assert np.allclose(np.diff(s.arrays["t"]), 1 / HZ)
    moved = {t.turn for t in trace.turns if t.feedback.get("moved_robot")}
    assert set(s.arrays["turn"].tolist()) == moved
    assert s.arrays["joint_positions"].shape == (len(s), 7) and s.arrays["env_action"].shape == (len(s), 8)
    frames = list(s.frames("robot0_eye_in_hand"))
    assert len(frames) == len(s) and frames[0].shape == (128, 128, 3)
    # the gripper closes during the episode and the command says so
    assert s.arrays["gripper_closed"][0] == np.False_ and s.arrays["gripper_closed"][-1] == np.True_


def test_overwriting_without_recording_removes_the_old_stream(tmp_path, recorded_lift):
    """An episode written over a recorded one without --record-steps keeps no stale steps/."""
    import shutil

    folder = tmp_path / "ep"
    shutil.copytree(recorded_lift[0], folder)
    run_lift(folder, None)
    assert not (folder / "steps").exists()


def test_rate_that_does_not_divide_the_control_rate_is_refused_before_writing(tmp_path):
    """--record-steps 7 at a 20 Hz controller: a ConfigError naming the rates, and no episode written."""
    folder = tmp_path / "ep"
    with pytest.raises(ConfigError, match="must divide the control rate 20 Hz"):
        run_lift(folder, 7.0)
    assert not (folder / "episode.json").exists()


def test_config_document_field_and_its_checks():
    """record_steps round-trips through the document; bad values are refused with the field named."""
    cfg = EpisodeConfig.from_dict({"task": "robosuite/lift", "record_steps": {"hz": 10, "size": 96}})
    assert EpisodeConfig.from_dict(cfg.to_dict()).record_steps == cfg.record_steps
    assert EpisodeConfig().record_steps.hz is None
    with pytest.raises(ConfigError, match="record_steps.hz"):
        EpisodeConfig.from_dict({"record_steps": {"hz": 0}})
    with pytest.raises(ConfigError, match="record_steps.size"):
        EpisodeConfig.from_dict({"record_steps": {"size": 4}})


def test_flags_are_generated_for_run_and_eval():
    """`waa run` and `waa eval` take --record-steps and --record-steps-size."""
    from waa.cli import build_parser

    p = build_parser()
    for argv in (["run", "robosuite/lift"], ["eval", "--tasks", "robosuite/lift"]):
        args = p.parse_args([*argv, "--record-steps", "20", "--record-steps-size", "64"])
        assert vars(args)["cfg:record_steps.hz"] == 20.0 and vars(args)["cfg:record_steps.size"] == 64
