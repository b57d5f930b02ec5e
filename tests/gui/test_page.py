"""The page in a real browser: a person lifts the cube of robosuite/lift by hand, and a second page only watches."""

from __future__ import annotations

import numpy as np
import pytest

from tests.gui.conftest import (
    ARTIFACTS,
    canvas_to_page,
    drag,
    episode_over,
    lift_drag,
    open_page,
    red_pixels,
    tcp_pixel,
    wait_turn,
)
from waa.gui.auth import new_token
from waa.gui.server import GuiServer
from waa.gui.session import GuiConfig, GuiSession
from waa.traces.reader import EpisodeTrace


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    """A GUI session on robosuite/lift with a person piloting (one world for the module)."""
    out = tmp_path_factory.mktemp("gui")
    session = GuiSession(GuiConfig(task="robosuite/lift", init=0, out_root=str(out), runs_root=str(out)))
    server = GuiServer(session, new_token()).start()
    session.start("human")
    yield server
    session.stop()
    server.stop()


def _shot(page, name: str) -> None:
    page.screenshot(path=str(ARTIFACTS / name), full_page=True)


def _feedback(page, turn: int) -> dict:
    view = wait_turn(page, turn)
    assert view["feedback"] is not None
    return view["feedback"]


def test_without_token_the_page_is_refused(served, browser):
    """The browser gets 403 for the page without the token."""
    page = browser.new_page()
    assert page.goto(served.base_url + "/").status == 403
    page.close()


def test_second_page_watches_and_cannot_act(served, browser):
    """The first page controls; a second sees the same Canvas read-only, its calls are refused, and it takes
    control when the first page leaves."""
    first = open_page(browser, served.url)
    wait_turn(first, 1)
    second = open_page(browser, served.url)
    view = wait_turn(second, 1)
    assert first.evaluate("waa.role") == "control" and second.evaluate("waa.role") == "watch"
    assert "read-only" in second.locator("#role").inner_text()
    assert second.locator("#quick button").first.is_disabled()
    second.evaluate("send({type: 'call', name: 'open_gripper', arguments: {}})")  # past the page's own check
    second.wait_for_function("waa.errors.length > 0")
    assert "another page controls the episode" in second.evaluate("waa.errors[0]")  # the server's refusal
    cube = red_pixels(second, view, "now")
    second.mouse.click(*canvas_to_page(second, cube.mean(axis=0)))
    second.wait_for_function("waa.errors.length > 1")  # a watcher's click is refused as it is made
    assert second.evaluate("waa.errors[1]") == "this page only watches"
    assert served.session.state()["turn"] == 1 and served.session.state()["awaiting"]
    _shot(second, "00_watcher.png")
    first.close()
    second.wait_for_function("waa.role === 'control'")  # the server hands control to the remaining page
    assert second.locator("#role").inner_text() == "you control"
    assert second.locator("#quick button").first.is_enabled()
    assert served.session.state()["turn"] == 1, "no call was made on the way"
    second.close()


def test_person_lifts_the_cube_with_the_agents_tools(served, browser):
    """Click -> point id, drag -> the previewed TCP move, box -> region, grasp previewed and executed, lift: success."""
    page = open_page(browser, served.url)
    view = wait_turn(page, 1)
    assert page.evaluate("document.getElementById('canvas').naturalWidth") == view["calibration"]["width"]
    assert page.locator("details.tool").count() == len(view["tools"])
    assert page.locator("details.tool[data-tool=move_tcp_delta] select option").count() == 3
    _shot(page, "01_first_canvas.png")

    cube = red_pixels(page, view, "now")
    assert len(cube) > 20, "the red cube is visible in NOW"
    page.mouse.click(*canvas_to_page(page, cube.mean(axis=0)))
    fb = _feedback(page, 2)
    assert fb["ok"] and fb["data"]["point_id"].startswith("point_")
    assert page.locator("#ref-point").inner_text() == fb["data"]["point_id"]
    assert fb["data"]["backend"] == "human" and fb["data"]["privileged"] is False
    _shot(page, "02_point.png")

    view = page.evaluate("waa.view")
    start = tcp_pixel(view, "contact_front")
    drag(page, start, start + [0, -45])
    page.wait_for_function("waa.staged && waa.preview && waa.preview.id === waa.previewId")
    preview = page.evaluate("waa.preview")
    assert preview["axis"] == "vertical" and preview["panel"] == "contact_front"
    assert page.locator("#drag-box").is_visible()
    _shot(page, "03_drag_preview.png")
    tcp0 = np.asarray(view["tcp"])
    page.keyboard.press("Enter")
    fb = _feedback(page, 3)
    assert fb["ok"], fb["message"]
    moved = np.asarray(page.evaluate("waa.view.tcp")) - tcp0
    assert np.linalg.norm(moved - np.asarray(preview["delta_m"])) < 0.005
    assert np.linalg.norm(preview["delta_m"]) > 0.01

    view = page.evaluate("waa.view")
    cube = red_pixels(page, view, "now")
    lo, hi = cube.min(axis=0) - 8, cube.max(axis=0) + 8
    drag(page, lo, hi)
    fb = _feedback(page, 4)
    assert fb["ok"] and fb["data"]["region_id"].startswith("region_"), fb["message"]
    page.keyboard.press("g")
    fb = _feedback(page, 5)
    assert fb["ok"] and fb["data"]["seeds"], fb["message"]
    page.keyboard.press("1")
    fb = _feedback(page, 6)
    assert fb["ok"] and fb["data"]["feasible"], fb["message"]
    _shot(page, "04_grasp_ghost.png")
    page.keyboard.press("e")
    fb = _feedback(page, 7)
    assert fb["ok"] and fb["message"].startswith("executed"), fb["message"]
    page.keyboard.press("c")
    view = wait_turn(page, 8)
    lift_drag(page, view)
    page.wait_for_function("waa.ended !== null", timeout=120_000)
    _shot(page, "05_lifted.png")
    ended = page.evaluate("waa.ended")
    assert ended["success"], ended
    assert not page.errors

    page.close()
    episode_over(served.session)
    trace = EpisodeTrace.open(served.session.out)
    assert trace.episode["pilot"]["name"] == "human" and trace.success is True
    names = [t.call["name"] for t in trace.turns]
    assert names == [
        "locate_point",
        "move_tcp_delta",
        "detect_region",
        "propose_grasps",
        "preview_grasp",
        "execute_action",
        "close_gripper",
        "move_tcp_delta",
    ]
    assert (trace.folder / "report.html").is_file()
    grounding = [b for b in trace.episode["backends"] if b["role"] == "grounding"]
    assert [(b["name"], b["privileged"]) for b in grounding] == [("human", False)]
