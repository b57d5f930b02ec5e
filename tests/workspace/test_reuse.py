"""Tests of what a Canvas reuses from the previous one built on the same capture."""

import numpy as np

from waa.workspace.reuse import CaptureMemo, array_key, camera_key
from waa.world.camera import Camera


def test_same_capture_reuses_and_a_new_one_recomputes():
    """An entry is computed once per capture and key; a new capture drops every entry."""
    memo, calls = CaptureMemo(), []

    def compute():
        calls.append(1)
        return len(calls)

    a, b = object(), object()
    memo.begin(a)
    assert memo.get("x", (1,), compute) == 1 and memo.get("x", (1,), compute) == 1
    assert memo.get("x", (2,), compute) == 2 and memo.hits == ["x"]
    memo.begin(a)
    assert memo.get("x", (1,), compute) == 1 and memo.hits == ["x"]
    memo.begin(b)
    assert not memo.has("x", (2,))
    assert memo.get("x", (1,), compute) == 3 and memo.hits == []
    assert memo.has("x", (1,)) and memo.hits == []  # asking does not count as a hit


def test_keys_are_exact():
    """Array and camera keys tell apart values that differ in the last bit, dtype or shape."""
    x = np.array([0.1, 0.2])
    assert array_key(x) == array_key(x.copy()) and array_key(None) is None
    assert array_key(x) != array_key(np.nextafter(x, 1.0)) and array_key(x) != array_key(x.astype(np.float32))
    assert array_key(x) != array_key(x.reshape(2, 1))
    c = Camera.look_at("c", [1.0, 0.0, 0.5], [0.0, 0.0, 0.0], 64, 48, 50.0)
    moved = Camera.look_at("c", [1.0, 0.0, 0.5 + 1e-9], [0.0, 0.0, 0.0], 64, 48, 50.0)
    assert camera_key(c) == camera_key(c.resized(64, 48)) and camera_key(c) != camera_key(moved)
    assert camera_key(c) != camera_key(c.resized(32, 24))
