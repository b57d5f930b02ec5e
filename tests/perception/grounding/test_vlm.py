"""The ``vlm`` grounding backend: a test model points / boxes a known object; depth lifts it to 3-D."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests.agents.openai_server import FakeOpenAI, completion, images_of, text_of
from waa.models.config import ModelConfig
from waa.models.coordinates import get_profile
from waa.perception.grounding.base import GroundingError, NotVisibleError, make_grounding
from waa.perception.grounding.vlm import VLMGroundingConfig, view_frame
from waa.world import make_world


@pytest.fixture(scope="module")
def scene():
    w = make_world("robosuite/lift", 2)
    view = w.camera("agentview", 256, 256)
    sim = make_grounding("sim")
    truth_point = sim.locate_point(w, "cube", view)
    truth_region = sim.detect_region(w, "cube", view)
    rgb = w.render(view).rgb
    yield w, view, truth_point, truth_region, rgb
    w.close()


def vlm(url: str, profile: str):
    return make_grounding("vlm", VLMGroundingConfig(ModelConfig(model="pointer", base_url=url), profile=profile))


@pytest.mark.parametrize("profile", ["pixel_xy", "norm_yx_1000"])
def test_point_lifts_to_within_1cm(scene, profile):
    """The model points at the cube's projected top centre (in the run's profile); the lift is < 1 cm off."""
    w, view, truth, _, rgb = scene
    coords = get_profile(profile).from_pixel(truth.pixel, view_frame(rgb)).tolist()
    with FakeOpenAI(lambda req: completion("", [("point_at", json.dumps({"point": coords}))])) as srv:
        g = vlm(srv.base_url, profile)
        p = g.locate_point(w, "the red cube", view)
    assert g.privileged is False and p.privileged is False and p.backend == "vlm"
    assert np.linalg.norm(p.position - truth.position) < 0.01
    req = srv.requests[0]
    assert np.array_equal(images_of(req)[0], rgb)  # the global view itself went to the model
    assert "the red cube" in text_of(req) and ("[y, x]" in text_of(req)) == (profile == "norm_yx_1000")


def test_box_gives_the_object_without_the_table(scene):
    """A box around the cube yields the cube's visible points; the table inside the box is dropped."""
    w, view, _, truth, rgb = scene
    u0, v0, u1, v1 = truth.bbox
    pad = 6  # a loose box, as a model draws it
    box = [u0 - pad, v0 - pad, u1 + pad, v1 + pad]
    with FakeOpenAI(lambda req: completion("", [("box_around", json.dumps({"box": box}))])) as srv:
        r = vlm(srv.base_url, "pixel_xy").detect_region(w, "red cube", view)
    inside = truth.contains(r.points, margin=0.01)
    assert len(r.points) > 50 and inside.mean() > 0.9
    assert np.linalg.norm(r.centroid[:2] - truth.centroid[:2]) < 0.015
    assert len(r.context) > 0 and r.bbox is not None and r.mask.sum() == len(r.points)


def test_not_visible_and_malformed_answers_are_clear_errors(scene):
    """not_visible -> NotVisibleError; a wrong-length point -> GroundingError naming the problem."""
    w, view, _, _, _ = scene
    answers = iter(
        [
            completion("", [("not_visible", json.dumps({"reason": "no such thing"}))]),
            completion("", [("point_at", json.dumps({"point": [10]}))]),
            completion("no call at all"),
        ]
    )
    with FakeOpenAI(lambda req: next(answers)) as srv:
        g = vlm(srv.base_url, "pixel_xy")
        with pytest.raises(NotVisibleError, match="no such thing"):
            g.locate_point(w, "unicorn", view)
        with pytest.raises(GroundingError, match="expected point"):
            g.locate_point(w, "cube", view, force_refresh=True)
        with pytest.raises(GroundingError, match="0 answers"):
            g.locate_point(w, "cube", view, force_refresh=True)
