"""Rendering through calibrated cameras: closing one world's renderers leaves another's frames intact."""

import numpy as np

from waa.world import make_world


def test_closing_a_renderer_does_not_corrupt_another():
    """A second world rendered and closed while the first one's GL context is current: the first
    world's next frame is the same image as before (MuJoCo frees GL objects in the current context)."""
    a = make_world("robosuite/lift", 0)
    try:
        cam = a.camera("agentview", 96, 96)
        before = a.render(cam).rgb.copy()
        b = make_world("robosuite/lift", 1)
        b.render(b.camera("agentview", 96, 96))
        a.render(cam)  # the first world's context is the current one now
        b.close()
        assert np.abs(a.render(cam).rgb.astype(int) - before).mean() < 1.0
    finally:
        a.close()
