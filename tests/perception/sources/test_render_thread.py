"""The render thread: frames drawn with its own GL context, beside the caller's."""

import threading

import numpy as np
import pytest

from waa.perception.sources.fast_render import FastRGBDRenderer
from waa.perception.sources.render_thread import RenderThread
from waa.world import make_world


@pytest.fixture(scope="module")
def world():
    w = make_world("robosuite/lift", 0)
    yield w
    w.close()


def _threads() -> set[str]:
    return {t.name for t in threading.enumerate() if t.name.startswith("waa-render")}


def test_frames_drawn_in_the_thread_equal_the_callers(world):
    """A frame drawn in the worker thread is bit-identical to the caller's, drawn at the same time."""
    here = FastRGBDRenderer(world.model, world.T_world_base)
    thread = RenderThread(world.model, world.T_world_base, 96)
    try:
        cam = world.camera("agentview", 96, 96)
        away = thread.submit(lambda r: (threading.current_thread().name, r.render_rgbd(world.data, cam)))
        mine = here.render_rgbd(world.data, cam)
        name, theirs = away.result()
        assert name.startswith("waa-render") and name != threading.current_thread().name
        assert np.isfinite(mine.depth).mean() > 0.5
        assert np.array_equal(mine.rgb, theirs.rgb) and np.array_equal(mine.depth, theirs.depth)
    finally:
        thread.close()
        here.close()


def test_a_failing_job_raises_from_its_future_and_the_thread_goes_on(world):
    """A job's exception comes back with its future; the next job still runs."""
    thread = RenderThread(world.model, world.T_world_base, 64)
    try:
        with pytest.raises(ZeroDivisionError, match="division"):
            thread.submit(lambda r: 1 / 0).result()
        frame = thread.submit(lambda r: r.render_rgbd(world.data, world.camera("agentview", 64, 64))).result()
        assert frame.rgb.shape == (64, 64, 3)
    finally:
        thread.close()


def test_close_ends_the_thread(world):
    """Closing frees the context in its thread and ends that thread."""
    before = _threads()
    thread = RenderThread(world.model, world.T_world_base, 64)
    assert len(_threads() - before) == 1
    thread.close()
    assert _threads() - before == set()


def test_a_thread_without_a_context_is_not_left_behind(world, monkeypatch):
    """When its context cannot be made, the constructor raises and no worker thread stays."""
    before = _threads()

    def refuse(self, width, height):
        raise RuntimeError("no second context")

    monkeypatch.setattr(FastRGBDRenderer, "prepare_context", refuse)
    with pytest.raises(RuntimeError, match="no second context"):
        RenderThread(world.model, world.T_world_base, 64)
    assert _threads() - before == set()
