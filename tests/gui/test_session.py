"""The GUI session's refusals: unknown tasks, bad inits and agent controls without an agent."""

from __future__ import annotations

import pytest

from waa.gui.errors import GuiError
from waa.gui.session import GuiConfig, GuiSession


def test_start_refuses_an_unknown_task_or_a_negative_init(tmp_path):
    """What the page's task and init fields send is checked before any episode starts."""
    session = GuiSession(GuiConfig(out_root=str(tmp_path)))
    with pytest.raises(GuiError, match="unknown task 'nope/7'"):
        session.start("human", task="nope/7")
    with pytest.raises(GuiError, match="init must be >= 0"):
        session.start("human", init=-1)
    assert not session.running and session.state()["task"] == GuiConfig().task


def test_agent_controls_need_an_agent_episode(tmp_path):
    """Pause, take over and hand back are refused with the reason while no agent pilots."""
    session = GuiSession(GuiConfig(out_root=str(tmp_path)))
    with pytest.raises(GuiError, match="apply to an agent episode"):
        session.control("take_over")


def test_check_start_refuses_an_unknown_pilot_without_stopping_anything(tmp_path):
    """An unknown pilot name is refused with the registered ones listed; the defaults fill task and init."""
    session = GuiSession(GuiConfig(out_root=str(tmp_path)))
    with pytest.raises(GuiError, match=r"unknown pilot 'nobody': one of .*\bhuman\b"):
        session.check_start("nobody")
    assert session.check_start("scripted", None, None) == (GuiConfig().task, GuiConfig().init)
    assert not session.running
