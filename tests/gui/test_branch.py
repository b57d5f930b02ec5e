"""Watching an agent live, pausing it, taking over and handing back; then branching its trace by hand from the page."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.gui.conftest import (
    ARTIFACTS,
    canvas_to_page,
    episode_over,
    lift_drag,
    open_page,
    red_pixels,
    wait_turn,
)
from waa.gui.auth import new_token
from waa.gui.server import GuiServer
from waa.gui.session import GuiConfig, GuiSession
from waa.skills.demos import read_demonstrations
from waa.skills.evolution.teaching import branch_turn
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
    """Pause the scripted pilot, take over, point once by hand, hand back: three traces, each naming its parent
    and turn; then continue the last one from a middle turn by hand."""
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
    agent, person, back = (EpisodeTrace.open(p) for p in page.evaluate("waa.traces"))
    assert agent.episode["outcome"]["terminated_by"] == "handed_over" and agent.episode["pilot"]["name"] == "scripted"
    assert [t.turn for t in agent.turns] == list(range(1, taken))
    assert person.episode["parent"]["turn"] == taken and person.episode["parent"]["run_dir"] == str(agent.folder)
    assert person.episode["pilot"]["name"] == "human"
    assert person.episode["outcome"]["terminated_by"] == "handed_over"
    (call,) = [t.call for t in person.turns]
    assert call["name"] == "locate_point" and " @ [" in call["arguments"]["query"]
    assert back.episode["parent"]["turn"] == taken + 1 and back.episode["parent"]["run_dir"] == str(person.folder)
    assert back.episode["pilot"]["name"] == "scripted" and back.success, [t.call["name"] for t in back.turns]
    assert not any(" @ [" in str(t.call.get("arguments")) for t in back.turns), "the agent's turns are its own"
    demos = read_demonstrations(served.session.config.out_root, restore=False)
    correction = next(d for d in demos if Path(d.path).resolve() == person.folder.resolve())
    attempt, turn = branch_turn(correction, demos)  # what skill evolution's teaching pairs
    assert Path(attempt.path).resolve() == agent.folder.resolve() and turn == taken
    live = back

    page.click("#refresh")
    rel = str(live.folder.relative_to(served.session.config.runs_root))
    page.wait_for_function(f"[...document.querySelectorAll('#episodes option')].some(o => o.value === {rel!r})")
    page.select_option("#episodes", rel)
    page.click("#open-episode")
    page.wait_for_function("waa.recorded !== null")
    middle = next(t.turn for t in live.turns if t.call["name"] == "execute_action")
    assert live[0].turn < middle < live[-1].turn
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
    episode_over(served.session)
    branch = EpisodeTrace.open(served.session.out)
    assert branch.episode["parent"]["turn"] == middle
    assert branch.episode["parent"]["run_dir"].rstrip("/").endswith(live.folder.name)
    assert branch.episode["pilot"]["name"] == "human" and branch.success
    assert [t.call["name"] for t in branch.turns] == ["execute_action", "close_gripper", "move_tcp_delta"]
    assert not page.errors
    page.close()
