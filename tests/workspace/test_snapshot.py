"""Tests of write_canvas (what `waa canvas` runs) and the sample ghost."""

import json

import numpy as np
import pytest
from PIL import Image

from waa.perception.errors import UnknownSourceError
from waa.workspace.snapshot import sample_ghost_configuration, write_canvas


def test_sample_ghost_is_near_and_within_limits():
    """The sample goal differs from the current joints by a few degrees and respects the limits."""
    q = np.zeros(7)
    limits = np.array([[-0.05, 0.05]] * 7)
    g = sample_ghost_configuration(q, limits)
    d = np.abs(np.asarray(g.q_goal) - q)
    assert d.max() <= 0.05 + 1e-12 and d.max() > 0.0 and g.label


def test_write_canvas_with_preview(tmp_path):
    """write_canvas saves the PNG and the calibration, recording the sample ghost."""
    out = write_canvas("robosuite/lift", 0, "sim", tmp_path / "c.png", preview=True)
    img = Image.open(out)
    meta = json.loads(out.with_suffix(".json").read_text())
    assert img.size == (meta["width"], meta["height"])
    assert meta["source"] == "sim" and meta["task"] == "robosuite/lift" and len(meta["ghost"]["q_goal"]) == 7
    assert [p["title"] for p in meta["panels"]] == ["NOW", "Contact Front", "Contact Side", "Wrist"]


def test_unknown_source_fails_before_building_a_world(tmp_path):
    """A bad source name raises UnknownSourceError and writes nothing."""
    with pytest.raises(UnknownSourceError):
        write_canvas("robosuite/lift", 0, "nope", tmp_path / "c.png")
    assert not (tmp_path / "c.png").exists()
