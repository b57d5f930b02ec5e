"""Watching an agent live, pausing it, taking over and handing back; then branching its trace by hand from the page."""

from __future__ import annotations

import pytest

from tests.gui.conftest import (
    ARTIFACTS,
    canvas_to_page,
    lift_drag,
    open_page,
    red_pixels,
    wait_turn,
)
from waa.gui.auth import new_token
from waa.gui.server import GuiServer
from waa.gui.session import GuiConfig, GuiSession
from waa.traces.reader import EpisodeTrace


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    """A GUI session on robosuite/lift, nothing started yet."""
    out = tmp_path_factory.mktemp("gui_branch")
    session = GuiSession(GuiConfig(task="robosuite/lift", init=0, out_root=str(out), runs_root=str(out)))
    server = GuiServer(session, new_token()).start()
    yield server
    session.stop()
    server.stop()


def test_take_over_a_scripted_episode_then_branch_it_and_finish_by_hand(served, browser):
    """Pause the scripted pilot, point once by hand, hand back; then continue its trace from a middle turn by hand."""
    page = open_page(browser, served.url)
    page.select_option("#pilot", "scripted")
    page.click("#start")
    page.wait_for_function("waa.view && waa.view.turn >= 1 && waa.frames > 0", timeout=120_000)
    page.keyboard.press("p")
    page.wait_for_function("waa.view.paused === true")
    page.keyboard.press("t")
    view = wait_turn(page, 1)
    taken = view["turn"]
    cube = red_pixels(page, view, "now")
    page.mouse.click(*canvas_to_page(page, cube.mean(axis=0)))
    page.wait_for_function(f"waa.view.turn > {taken}")
    page.keyboard.press("b")
    page.wait_for_function("waa.ended !== null", timeout=240_000)
    live = EpisodeTrace.open(served.session.out)
    calls = [t.call for t in live.turns]
    assert calls[taken - 1]["name"] == "locate_point" and " @ [" in calls[taken - 1]["arguments"]["query"]
    assert sum(" @ [" in str(c.get("arguments")) for c in calls) == 1, "only the person's turn is a gesture"
    assert live.episode["pilot"]["name"] == "scripted" and live.success, [c["name"] for c in calls]

    page.click("#refresh")
    rel = str(live.folder.relative_to(served.session.config.runs_root))
    page.wait_for_function(f"[...document.querySelectorAll('#episodes option')].some(o => o.value === {rel!r})")
    page.select_option("#episodes", rel)
    page.click("#open-episode")
    page.wait_for_function("waa.recorded !== null")
    middle = next(t.turn for t in live.turns if t.call["name"] == "execute_action")
    assert 1 < middle < len(live)
    page.locator("#scrub").fill(str(middle))
    assert page.locator("#rec-call").inner_text().startswith("execute_action(")
    page.wait_for_function("document.getElementById('rec-canvas').naturalWidth > 0")
    page.screenshot(path=str(ARTIFACTS / "10_scrub.png"), full_page=True)
    page.click("#continue-human")
    page.wait_for_function("waa.ended === null && waa.view && waa.awaiting", timeout=120_000)
    assert page.evaluate("waa.view.context").count("PENDING ACTION: action_") == 1
    page.keyboard.press("e")
    page.wait_for_function("waa.awaiting && waa.view.feedback && waa.view.feedback.message.startsWith('executed')")
    page.keyboard.press("c")
    page.wait_for_function("waa.awaiting && waa.view.feedback && waa.view.feedback.message.startsWith('closed')")
    view = page.evaluate("waa.view")
    page.screenshot(path=str(ARTIFACTS / "11_branch_before_lift.png"), full_page=True)
    lift_drag(page, view)
    page.wait_for_function("waa.ended !== null", timeout=120_000)
    page.screenshot(path=str(ARTIFACTS / "12_branch_finished.png"), full_page=True)
    assert page.evaluate("waa.ended.success")
    served.session.wait(60)
    branch = EpisodeTrace.open(served.session.out)
    assert branch.episode["parent"]["turn"] == middle
    assert branch.episode["parent"]["run_dir"].rstrip("/").endswith(live.folder.name)
    assert branch.episode["pilot"]["name"] == "human" and branch.success
    assert [t.call["name"] for t in branch.turns] == ["execute_action", "close_gripper", "move_tcp_delta"]
    assert not page.errors
    page.close()
