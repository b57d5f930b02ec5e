"""The human grounding backend: clicks and boxes on a Canvas lifted with that panel's depth."""

from __future__ import annotations

import numpy as np
import pytest

from tests.gui.synthetic import BLOCK, canvas, canvas_pixel
from waa.perception.grounding.base import GroundingError, NotVisibleError, make_grounding
from waa.perception.grounding.human import HumanGrounding, is_gesture, parse_gesture


@pytest.fixture
def backend():
    b = HumanGrounding()
    b.observe_canvas(canvas())
    return b


def _q(words: str, nums) -> str:
    return f"{words} @ [{', '.join(f'{v:.2f}' for v in nums)}]"


def test_gestures_are_parsed_and_words_are_not_gestures():
    """'words @ [..]' splits into the words and the numbers; plain words are no gesture."""
    assert parse_gesture("bowl rim @ [12.5, 40]", 2) == ("bowl rim", [12.5, 40.0])
    assert is_gesture("@ [1, 2, 3, 4]") and not is_gesture("the red cube")
    with pytest.raises(GroundingError, match=r"end the query with '@ \[x, y\]'"):
        parse_gesture("the red cube", 2)
    with pytest.raises(GroundingError, match="expected 4 numbers"):
        parse_gesture("cube @ [1, 2]", 4)


def test_click_is_lifted_to_the_surface_under_it(backend):
    """A click on the block's top face in either panel lands on that face (within a few mm)."""
    top = np.array([0.01, -0.005, BLOCK[1, 2]])
    for name in ("now", "contact_front"):
        c = backend.canvas
        p = backend.locate_point(None, _q("block top", canvas_pixel(c, name, top)), c.panel(name).camera)
        assert np.linalg.norm(p.position - top) < 0.006, name
        assert p.backend == "human" and p.privileged is False and p.on == "block top"


def test_box_gives_the_block_without_the_table(backend):
    """A box around the block in NOW keeps the points above the table: the block, all of it inside its bounds."""
    c = backend.canvas
    corners = np.array([canvas_pixel(c, "now", [x, y, z]) for x in (-0.05, 0.05) for y in (-0.05, 0.05) for z in (0,)])
    box = [*corners.min(axis=0), *corners.max(axis=0)]
    r = backend.detect_region(None, _q("small block", box), c.panel("now").camera)
    assert r.label == "small_block" and r.backend == "human" and not r.privileged
    assert np.all(r.points[:, 2] > 0.004)
    assert np.all(np.abs(r.points[:, :2]) < 0.03 + 1e-3)
    assert r.mask.sum() == len(r.points) and len(r.context) > 0


def test_bad_gestures_are_refused_with_the_reason(backend):
    """Outside every panel, across two panels, into empty space, before any Canvas: refused, saying why."""
    c = backend.canvas
    cam = c.panel("now").camera
    with pytest.raises(GroundingError, match="in no panel"):
        backend.locate_point(None, "x @ [0, 0]", cam)
    a, b = c.panel("now").rect, c.panel("contact_front").rect
    with pytest.raises(GroundingError, match="spans"):
        backend.detect_region(None, _q("x", [a[0] + 5, a[1] + 5, b[0] + 5, b[1] + 5]), cam)
    sky = c.to_canvas("contact_front", [2.0, 2.0])
    with pytest.raises(NotVisibleError, match="no depth"):
        backend.locate_point(None, _q("sky", sky), cam)
    with pytest.raises(GroundingError, match="no Canvas"):
        HumanGrounding().locate_point(None, "x @ [10, 10]", cam)


def test_registered_backends_record_their_privilege():
    """'human' reads nothing privileged; 'human+sim' grounds words with sim and says so."""
    assert make_grounding("human").privileged is False
    assert make_grounding("human+sim").privileged is True
