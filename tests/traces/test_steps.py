"""The steps/ layout: written chunks read back exactly; malformed headers and chunks refused with FILE: reason."""

import io
import json

import numpy as np
import pytest

from waa.traces.errors import RecordedDataError
from waa.traces.recorded import RecordedFolder
from waa.traces.steps import STEPS_HEADER, StepsHeader, StepsWriter, has_steps, read_steps

CAMS = ["agentview", "robot0_eye_in_hand"]


def _chunk(n: int, t0: float, size: int = 16) -> dict:
    rng = np.random.default_rng(int(t0 * 100))
    gray = np.linspace(0, 255, size, dtype=np.uint8)
    image = np.repeat(np.repeat(gray[None, :, None], size, 0), 3, 2)  # a smooth ramp: JPEG keeps it closely
    return {
        "t": t0 + np.arange(n) * 0.05,
        "joint_positions": rng.normal(size=(n, 7)),
        "gripper_opening": rng.uniform(0, 0.08, n),
        "tcp_position": rng.normal(size=(n, 3)),
        "tcp_quat_xyzw": np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)),
        "joint_target": rng.normal(size=(n, 7)),
        "gripper_closed": np.arange(n) % 2 == 0,
        "env_action": rng.uniform(-1, 1, (n, 8)),
        **{f"image/{c}": np.stack([image] * n) for c in CAMS},
    }


def _write(folder, chunks=((3, 0.0, 1), (2, 0.15, 2))) -> StepsWriter:
    w = StepsWriter(folder, StepsHeader(hz=20.0, control_hz=20.0, cameras=CAMS, size=16))
    for n, t0, turn in chunks:
        w.write(_chunk(n, t0), turn)
    return w


def test_round_trip(tmp_path):
    """Two chunks come back as one stream: arrays exact, turns per sample, frames close to the originals."""
    w = _write(tmp_path)
    assert (w.chunks, w.samples) == (2, 5)
    files = RecordedFolder(tmp_path)
    assert has_steps(files)
    s = read_steps(files)
    assert len(s) == 5
    assert s.arrays["turn"].tolist() == [1, 1, 1, 2, 2]
    assert np.allclose(s.arrays["t"], np.arange(5) * 0.05)
    assert np.array_equal(s.arrays["joint_positions"][:3], _chunk(3, 0.0)["joint_positions"])
    frames = list(s.frames("agentview"))
    assert len(frames) == 5 and np.abs(frames[0].astype(int) - _chunk(1, 0)["image/agentview"][0]).mean() < 3
    assert len(list(s.jpegs("robot0_eye_in_hand"))) == 5


def test_folder_without_stream(tmp_path):
    """No steps/: has_steps is false and reading says the header is missing."""
    files = RecordedFolder(tmp_path)
    assert not has_steps(files)
    with pytest.raises(RecordedDataError, match="steps header is missing"):
        read_steps(files)


def _rewrite(path, **changes):
    with np.load(path, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    for k, v in changes.items():
        if v is None:
            arrays.pop(k)
        else:
            arrays[k] = v
    np.savez(path, **arrays)


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"joint_positions": np.zeros((3, 6))}, "joint_positions has shape"),
        ({"t": np.array([0.0, np.nan, 0.1])}, "not finite"),
        ({"turn": None}, "turn missing"),
        ({"jpeg_end/agentview": np.array([1, 2, 10**9])}, "frame offsets of camera 'agentview'"),
        ({"jpeg/agentview": None}, "frames of camera 'agentview' are missing"),
        ({"gripper_closed": np.zeros(3)}, "gripper_closed has shape"),
    ],
)
def test_malformed_chunk_is_refused(tmp_path, change, match):
    """A chunk with a wrong shape, kind, missing member, bad offsets or non-finite number names itself."""
    _write(tmp_path)
    _rewrite(tmp_path / "steps/chunk_0000.npz", **change)
    with pytest.raises(RecordedDataError, match=match):
        read_steps(RecordedFolder(tmp_path))


def test_pickled_member_is_refused(tmp_path):
    """An object array (a pickle inside the .npz) is refused, never unpickled."""
    _write(tmp_path)
    path = tmp_path / "steps/chunk_0000.npz"
    with np.load(path, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["t"] = np.array([{"a": 1}, 2, 3], dtype=object)
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    path.write_bytes(buf.getvalue())
    with pytest.raises(RecordedDataError, match="chunk_0000.npz: not a readable array file"):
        read_steps(RecordedFolder(tmp_path))


def test_time_must_increase_over_chunks(tmp_path):
    """Chunks whose times go backwards are refused."""
    _write(tmp_path, chunks=((3, 1.0, 1), (2, 0.0, 2)))
    with pytest.raises(RecordedDataError, match="sample times do not increase"):
        read_steps(RecordedFolder(tmp_path))


@pytest.mark.parametrize(
    ("header", "match"),
    [
        ({"format": 99}, "not a steps header of format 1"),
        ({"hz": 40.0}, "rate 40.0 / control rate 20.0"),
        ({"cameras": ["../x"]}, "camera names must be plain names"),
        ({"size": "big"}, "malformed steps header"),
    ],
)
def test_malformed_header_is_refused(tmp_path, header, match):
    """A header of another format, an impossible rate, a camera name with a path or a bad type is refused."""
    _write(tmp_path)
    path = tmp_path / STEPS_HEADER
    path.write_text(json.dumps({**json.loads(path.read_text()), **header}))
    with pytest.raises(RecordedDataError, match=match):
        read_steps(RecordedFolder(tmp_path))
