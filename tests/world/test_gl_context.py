"""GL contexts across threads: a renderer used by a finished thread is closed or reused safely."""

import threading

import mujoco
import numpy as np

from waa.world.camera import Camera
from waa.world.gl_context import close_renderer, release_current
from waa.world.render import MujocoRenderer

XML = """<mujoco><worldbody><light pos="0 0 2"/><geom type="box" size=".1 .1 .1" rgba="1 0 0 1" group="1"/>
</worldbody></mujoco>"""


def _scene():
    model = mujoco.MjModel.from_xml_string(XML)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    cam = Camera.look_at("test", np.array([0.6, 0.0, 0.4]), np.zeros(3), 32, 32, 45.0)
    return MujocoRenderer(model, np.eye(4)), data, cam


def _in_thread(fn) -> None:
    t = threading.Thread(target=fn)
    t.start()
    t.join(30)  # a hang guard
    assert not t.is_alive(), "the drawing thread did not finish"


def test_a_thread_that_let_go_hands_its_renderer_to_the_next():
    """After release_current() in the drawing thread, another thread renders the same image and frees it."""
    renderer, data, cam = _scene()
    seen = {}

    def draw() -> None:
        seen["rgb"] = renderer.render(data, cam).rgb.copy()
        release_current()

    _in_thread(draw)
    again = renderer.render(data, cam).rgb
    assert seen["rgb"][16, 16, 0] > seen["rgb"][16, 16, 1] and np.array_equal(again, seen["rgb"])
    (r,) = renderer._renderers.values()
    renderer.close()
    assert r._gl_context is None and r._mjr_context is None


def test_closing_a_renderer_another_thread_holds_does_not_raise():
    """A context still current in a finished thread cannot be made current here: it is left, not freed wrongly."""
    renderer, data, cam = _scene()
    _in_thread(lambda: renderer.render(data, cam))
    (r,) = renderer._renderers.values()
    close_renderer(r)
    assert r._gl_context is None and r._mjr_context is None
