"""Tests of write_canvas (what `waa canvas` runs) and its sample proposal."""

import json

import pytest
from PIL import Image

from waa.perception.errors import UnknownSourceError
from waa.workspace.snapshot import write_canvas


def test_write_canvas_with_preview(tmp_path):
    """write_canvas saves the PNG and the calibration, recording the rehearsed sample proposal."""
    out = write_canvas("robosuite/lift", 0, "sim", tmp_path / "c.png", preview=True)
    img = Image.open(out)
    meta = json.loads(out.with_suffix(".json").read_text())
    assert img.size == (meta["width"], meta["height"])
    assert meta["source"] == "sim" and meta["task"] == "robosuite/lift" and len(meta["preview"]["q_goal"]) == 7
    assert meta["preview"]["feasibility"]["ok"] is True
    assert [p["title"] for p in meta["panels"]] == ["NOW", "Contact Front", "Contact Side", "Wrist"]


def test_unknown_source_fails_before_building_a_world(tmp_path):
    """A bad source name raises UnknownSourceError and writes nothing."""
    with pytest.raises(UnknownSourceError, match=r"unknown point-cloud source 'nope'"):
        write_canvas("robosuite/lift", 0, "nope", tmp_path / "c.png")
    assert not (tmp_path / "c.png").exists()
