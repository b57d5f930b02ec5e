"""A LIBERO-Pro task solved from the page; the person's trace reads back, reports and exports like an agent's."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.gui.conftest import ARTIFACTS, episode_over, open_page
from waa.agents.pilot import make_pilot
from waa.eval.report import TABLES_FILE, write_reports
from waa.gui.auth import new_token
from waa.gui.server import GuiServer
from waa.gui.session import GuiConfig, GuiSession
from waa.traces.reader import EpisodeTrace
from waa.train.export import ExportConfig, export

TASK, INIT = "libero_pro/object_swap/2", 42


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    """A GUI session on a LIBERO-Pro task; text queries are grounded from the simulator (recorded as privileged)."""
    out = tmp_path_factory.mktemp("gui_libero")
    config = GuiConfig(task="robosuite/lift", out_root=str(out / "gui"), runs_root=str(out), grounding="human+sim")
    session = GuiSession(config)
    server = GuiServer(session, new_token()).start()
    yield server
    session.stop()
    server.stop()


def test_a_person_following_the_experts_plan_solves_a_libero_pro_task(served, browser, tmp_path):
    """Every call goes page -> WebSocket -> the person's turn; the benchmark's check says success, and the trace
    is read by the trace reader, `waa report` and the SFT export."""
    session = served.session
    page = open_page(browser, served.url)
    page.wait_for_function("document.getElementById('task').value !== ''")
    page.fill("#task", TASK)
    page.fill("#init", str(INIT))
    page.select_option("#pilot", "human")
    page.click("#start")
    page.wait_for_function("waa.view && waa.awaiting && waa.frames > 0", timeout=180_000)
    plan = make_pilot("scripted")  # the person's decisions: the expert's, sent by hand through the page
    plan.reset(session.view.instruction)
    for _ in range(80):
        done = page.evaluate("waa.ended !== null")
        if done:
            break
        turn = page.evaluate("waa.view.turn")
        action = plan.act(session.view)
        page.evaluate("([n, a]) => call(n, a)", [action.name, action.arguments])
        page.wait_for_function(f"waa.ended !== null || (waa.awaiting && waa.view.turn > {turn})", timeout=180_000)
    page.screenshot(path=str(ARTIFACTS / "20_libero_by_hand.png"), full_page=True)
    ended = page.evaluate("waa.ended")
    assert ended["success"], ended
    episode_over(session)

    trace = EpisodeTrace.open(session.out)
    assert trace.success and trace.episode["pilot"]["name"] == "human" and trace.episode["task"] == TASK
    assert trace.episode["usage"]["human_turns"] == len(trace)
    assert {"role": "grounding", "name": "human+sim", "privileged": True, "detail": {}} in trace.episode["backends"]

    write_reports(session.config.out_root)
    tables = (Path(session.config.out_root) / TABLES_FILE).read_text()
    assert "LIBERO-Pro success" in tables and "1 episodes, 1 successes" in tables

    summary = export(ExportConfig(runs=[session.config.out_root], out=str(tmp_path / "sft"), in_domain="0-49"))
    assert summary.episodes_used == 1 and sum(summary.examples.values()) >= len(trace) // 2
    assert not page.errors
    page.close()
