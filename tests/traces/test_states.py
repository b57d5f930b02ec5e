"""Simulator snapshots in side files: exact round trip without pickles."""

import numpy as np
import pytest

from waa.traces import TraceFormatError, load_state, save_state


def test_exact_round_trip_with_nested_values(tmp_path):
    """Float lists, ints, bools, strings and nested dicts come back equal and with their Python types."""
    state = {
        "task": "libero_pro/spatial_swap/3",
        "init_index": 7,
        "mujoco": [0.1, 1 / 3, -2.5e-17, 1e300],
        "ids": [1, 2, 3],
        "flags": [True, False],
        "empty": [],
        "nested": {"q": [[0.0, 1.0], [2.0, 3.0]], "name": "x"},
        "none": None,
    }
    path = save_state(state, tmp_path / "s.npz")
    back = load_state(path)
    assert back == state
    assert isinstance(back["mujoco"], list) and isinstance(back["ids"][0], int)


def test_numpy_arrays_stay_arrays(tmp_path):
    """A value given as an ndarray comes back as an ndarray of the same dtype."""
    back = load_state(save_state({"a": np.arange(5, dtype=np.int32)}, tmp_path / "s.npz"))
    assert isinstance(back["a"], np.ndarray) and back["a"].dtype == np.int32


def test_unreadable_file(tmp_path):
    """A damaged side file raises a trace error naming the file."""
    p = tmp_path / "bad.npz"
    p.write_bytes(b"garbage")
    with pytest.raises(TraceFormatError, match="bad.npz"):
        load_state(p)
