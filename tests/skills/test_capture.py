"""Capture: a recorded Canvas panel becomes a reference image with its calibration; the skill stays valid."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

from tests.skills.skill_folders import copy_library
from waa.skills import CaptureError, load_skill
from waa.skills.capture import CaptureRequest, capture
from waa.traces import EpisodeInfo, EpisodeWriter


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """A one-turn trace of robosuite/lift written as the episode loop writes it (Canvas + its panels)."""
    from waa.harness import Harness
    from waa.world import make_world

    world = make_world("robosuite/lift", 0)
    h = Harness(world)
    try:
        canvas = h.build_canvas()
        run = tmp_path_factory.mktemp("run") / "episode"
        with EpisodeWriter(run, EpisodeInfo("robosuite/lift", 0, world.instruction, {"name": "test"})) as w:
            call, fb = h.call("detect_region", {"query": "cube"})
            w.record_turn(
                prompt="p",
                call=call,
                feedback=fb,
                canvas=canvas.image,
                extra={"canvas_calibration": canvas.calibration()},
            )
            w.finish(False)
    finally:
        h.close()
        world.close()
    return run, canvas


def test_capture_crops_the_panel_exactly_and_updates_the_state_card(recorded, tmp_path):
    """The PNG is the panel's pixels, the JSON its rect and camera, and the skill validates with the new reference."""
    run, canvas = recorded
    skill = copy_library(tmp_path) / "pick_place"
    png = capture(CaptureRequest(run, 1, "contact_side", skill / "states" / "grasped", "negative", caption="one side"))
    panel = canvas.panel("contact_side")
    assert np.array_equal(np.asarray(Image.open(png).convert("RGB")), panel.rgb)
    cal = json.loads(png.with_suffix(".json").read_text())
    assert cal["rect"] == list(panel.rect) and cal["camera"] == panel.camera.to_dict() and cal["panel"] == panel.name
    s = load_skill(skill)
    (ref,) = s.states["grasped"].references
    assert (ref.id, ref.polarity, ref.panel) == ("grasped_contact_side_t1", "negative", "contact_side")
    assert ref.caption == "one side"
    assert ref.source == {"run": str(run), "turn": 1}


def test_new_state_needs_its_text_and_ids_stay_unique(recorded, tmp_path):
    """A new state card needs --holds and --check; a second capture with the same id is refused."""
    run, _ = recorded
    skill = copy_library(tmp_path) / "stack"
    new = skill / "states" / "lifted"
    with pytest.raises(CaptureError, match="give --holds TEXT and at least one --check"):
        capture(CaptureRequest(run, 1, "now", new))
    capture(CaptureRequest(run, 1, "now", new, reference_id="lift_now", holds="Held above.", checks=("Gap below.",)))
    assert load_skill(skill).states["lifted"].references[0].id == "lift_now"
    with pytest.raises(CaptureError, match="'lift_now' is already used"):
        capture(CaptureRequest(run, 1, "contact_front", skill / "states" / "stacked", reference_id="lift_now"))


def test_capture_refuses_unknown_turn_panel_and_skill(recorded, tmp_path):
    """A missing turn, panel or skill folder is a clear error, and nothing is written."""
    run, _ = recorded
    skill = copy_library(tmp_path) / "stack"
    state = skill / "states" / "stacked"
    before = sorted(p.name for p in state.iterdir())
    with pytest.raises(CaptureError, match="turn 7 is not in"):
        capture(CaptureRequest(run, 7, "now", state))
    with pytest.raises(CaptureError, match="no panel 'top'; its panels are: now, contact_front"):
        capture(CaptureRequest(run, 1, "top", state))
    with pytest.raises(CaptureError, match="of an existing skill"):
        capture(CaptureRequest(run, 1, "now", tmp_path / "nothing" / "states" / "x"))
    assert sorted(p.name for p in state.iterdir()) == before


def test_waa_skills_capture_command(recorded, tmp_path, capsys):
    """`waa skills capture RUN --turn N --panel P --to SKILL/STATE --library DIR` writes the reference and validates."""
    from waa.cli import main

    run, canvas = recorded
    lib = copy_library(tmp_path)
    argv = ["skills", "capture", str(run), "--turn", "1", "--panel", "contact_front", "--to", "stack/stacked"]
    assert main([*argv, "--library", str(lib), "--negative", "--caption", "tilted"]) == 0
    assert "captured contact_front of turn 1" in capsys.readouterr().out
    (ref,) = load_skill(lib / "stack").states["stacked"].references
    assert (ref.id, ref.polarity, ref.caption) == ("stacked_contact_front_t1", "negative", "tilted")
    assert main(["skills", "validate", str(lib)]) == 0
