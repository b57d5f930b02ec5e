"""`waa export lerobot`: the v3.0 layout from a recorded episode, read back with pyarrow and PyAV."""

import json

import av
import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from waa.cli import main
from waa.export.errors import ExportError
from waa.export.lerobot import LeRobotExportConfig, export_lerobot
from waa.traces.reader import EpisodeTrace
from waa.traces.steps import read_steps


@pytest.fixture(scope="module")
def dataset(recorded_lift, plain_lift, tmp_path_factory):
    """The recorded episode and the unrecorded one, exported at 20 fps."""
    out = tmp_path_factory.mktemp("lerobot") / "ds"
    summary = export_lerobot(LeRobotExportConfig(runs=[str(recorded_lift[0]), str(plain_lift[0])], out=str(out)))
    return out, summary, read_steps(EpisodeTrace.open(recorded_lift[0]).files)


def test_layout_and_totals(dataset):
    """meta/info.json, tasks, episodes, stats, one data file and one video per camera; the bare episode skipped."""
    out, s, stream = dataset
    info = json.loads((out / "meta/info.json").read_text())
    assert info["codebase_version"] == "v3.0" and info["fps"] == 20
    assert (info["total_episodes"], info["total_frames"], info["total_tasks"]) == (1, len(stream), 1)
    assert s.skipped and "no control-rate stream" in s.skipped[0]
    assert info["features"]["action"]["shape"] == [8] and info["features"]["observation.state"]["shape"] == [8]
    video = info["features"]["observation.images.wrist"]
    assert video["dtype"] == "video" and video["info"]["video.codec"] == "av1" and video["shape"] == [128, 128, 3]
    tasks = pd.read_parquet(out / "meta/tasks.parquet")
    assert list(tasks.index) == ["lift the red cube"] and tasks["task_index"].tolist() == [0]
    stats = json.loads((out / "meta/stats.json").read_text())
    assert stats["action"]["count"] == [len(stream)] and len(stats["observation.images.agentview"]["mean"]) == 3


def test_frames_follow_the_documented_conventions(dataset):
    """Rows: state = joints + opening, action = absolute joint targets + gripper ±1, timestamps frame/fps."""
    out, _, stream = dataset
    data = pq.read_table(out / "data/chunk-000/file-000.parquet").to_pydict()
    a = stream.arrays
    assert np.allclose(np.array(data["observation.state"])[:, :7], a["joint_positions"], atol=1e-6)
    assert np.allclose(np.array(data["action"])[:, :7], a["joint_target"], atol=1e-6)
    assert set(np.array(data["action"])[:, 7]) <= {-1.0, 1.0}
    assert np.allclose(data["timestamp"], np.arange(len(stream)) / 20)
    assert data["next.done"][-1] and not any(data["next.done"][:-1])
    ep = pq.read_table(out / "meta/episodes/chunk-000/file-000.parquet").to_pylist()[0]
    assert ep["success"] is True and ep["length"] == len(stream) and ep["tasks"] == ["lift the red cube"]
    assert (ep["dataset_from_index"], ep["dataset_to_index"]) == (0, len(stream))


def test_video_holds_the_recorded_frames(dataset):
    """Each camera's MP4 has one frame per row at i/fps, close to the recorded image."""
    out, _, stream = dataset
    with av.open(str(out / "videos/observation.images.agentview/chunk-000/file-000.mp4")) as f:
        frames = [(float(fr.pts * fr.time_base), fr.to_ndarray(format="rgb24")) for fr in f.decode(video=0)]
    assert len(frames) == len(stream)
    assert np.allclose([t for t, _ in frames], np.arange(len(stream)) / 20)
    recorded = list(stream.frames("agentview"))
    assert np.abs(frames[-1][1].astype(int) - recorded[-1]).mean() < 12


def test_subsampled_and_only_success(recorded_lift, tmp_path):
    """--fps 10 keeps every other sample; --only-success keeps the successful episode."""
    cfg = LeRobotExportConfig(runs=[str(recorded_lift[0])], out=str(tmp_path / "d"), fps=10, only_success=True)
    s = export_lerobot(cfg)
    n = len(read_steps(EpisodeTrace.open(recorded_lift[0]).files))
    assert (s.fps, s.episodes, s.frames) == (10, 1, (n + 1) // 2)


def test_refusals(recorded_lift, plain_lift, tmp_path):
    """A rate that does not divide the recording, nothing to export, or a non-empty folder: one clear error."""
    with pytest.raises(ExportError, match="recorded at 20 Hz, which 3 fps does not divide"):
        export_lerobot(LeRobotExportConfig(runs=[str(recorded_lift[0])], out=str(tmp_path / "a"), fps=3))
    with pytest.raises(ExportError, match="nothing to export: .*record episodes with --record-steps"):
        export_lerobot(LeRobotExportConfig(runs=[str(plain_lift[0])], out=str(tmp_path / "b")))
    (tmp_path / "c").mkdir()
    (tmp_path / "c" / "x").write_text("keep")
    with pytest.raises(ExportError, match="is not empty; pass --overwrite"):
        export_lerobot(LeRobotExportConfig(runs=[str(recorded_lift[0])], out=str(tmp_path / "c")))


def test_command_prints_a_summary_or_one_error_line(recorded_lift, plain_lift, tmp_path, capsys):
    """`waa export lerobot` prints the totals (exit 0), or one 'waa export lerobot: error:' line (exit 2)."""
    assert main(["export", "lerobot", str(recorded_lift[0]), "--out", str(tmp_path / "d")]) == 0
    assert "1 episodes" in capsys.readouterr().out
    assert main(["export", "lerobot", str(plain_lift[0]), "--out", str(tmp_path / "e")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("waa export lerobot: error: nothing to export")
