"""`waa export rerun`: the .rrd opened with rerun's own reader has the documented entities and timelines."""

import pytest
import rerun as rr

from waa.cli import main
from waa.export.rerun_log import RerunExportConfig, export_rerun


def _entities(path) -> dict[str, set[str]]:
    out: dict[str, set[str]] = {}
    for chunk in rr.chunk.RrdReader(str(path)).stream().to_chunks():
        out.setdefault(chunk.entity_path, set()).update(chunk.timeline_names)
    return out


@pytest.fixture(scope="module")
def recording(recorded_lift, tmp_path_factory):
    out = tmp_path_factory.mktemp("rerun") / "lift.rrd"
    return out, export_rerun(RerunExportConfig(run=str(recorded_lift[0]), out=str(out)))


def test_turn_entities_with_recomputed_points(recording):
    """Canvas, call/feedback logs, points, TCP, its path and the ghost, on the turn and sim_time timelines."""
    out, s = recording
    ents = _entities(out)
    for path in (
        "/canvas",
        "/log/call",
        "/log/feedback",
        "/world/points",
        "/world/tcp",
        "/world/tcp_path",
        "/world/ghost",
    ):
        assert {"turn", "sim_time"} <= ents[path], path
    assert s.turns == 6 and "/world" in ents and "/episode" in ents


def test_control_rate_streams(recording):
    """With --record-steps data: both camera streams and the joint, target and gripper plots on sim_time."""
    out, s = recording
    ents = _entities(out)
    for path in ("/cameras/agentview", "/cameras/robot0_eye_in_hand", "/joints/joint_1", "/joints/joint_7_target"):
        assert "sim_time" in ents[path], path
    assert "/gripper/opening" in ents and s.samples > 0


def test_without_simulator(plain_lift, tmp_path, capsys):
    """--no-sim on an episode without a stream: no points or control-rate entities, the rest is there."""
    out = tmp_path / "plain.rrd"
    assert main(["export", "rerun", str(plain_lift[0]), "--out", str(out), "--no-sim"]) == 0
    assert "6 turns, 0 control-rate samples" in capsys.readouterr().out
    ents = _entities(out)
    assert "/canvas" in ents and "/world/ghost" in ents
    assert not {"/world/points", "/cameras/agentview", "/joints/joint_1"} & set(ents)
