"""Strategies tried in turn: recovery between them, every refusal listed when all fail."""

import pytest

from waa.agents.scripted.skills import SkillFailed
from waa.agents.scripted.strategies import attempt


class _Pilot:
    refused: list[str]
    hand_quat = None
    view = None
    fingers_closed = False

    def __init__(self) -> None:
        self.refused = []


def _drive(gen):
    """Run a skill generator, answering every call with a refusal-free dummy (gripper calls and drags
    move the robot); returns (calls, result)."""

    class _Fb:
        ok, data, message, moved_robot = True, {}, "", False

    class _Moved(_Fb):
        moved_robot = True

    calls, result = [], None
    try:
        call = next(gen)
        while True:
            calls.append(call[0])
            call = gen.send(_Moved() if call[0] in ("close_gripper", "move_tcp_delta") else _Fb())
    except StopIteration as stop:
        result = stop.value
    return calls, result


def _fails(reason):
    def make():
        yield ("detect_region", {"query": "bowl"}, "look")
        raise SkillFailed(reason)

    return make


def _up(p, height):
    yield ("move_tcp_delta", {}, "up")


def _works():
    yield ("close_gripper", {}, "close")
    return "held"


def test_next_strategy_runs_after_a_refusal(monkeypatch):
    """When the first strategy fails having moved nothing, the second runs at once; its result is returned."""
    monkeypatch.setattr("waa.agents.scripted.strategies.lift", _up)
    p = _Pilot()
    calls, result = _drive(attempt(p, "lift the bowl", [("first", _fails("no grasp")), ("second", _works)]))
    assert result == "held" and calls == ["detect_region", "close_gripper"]
    assert p.refused == ["lift the bowl — first: no grasp"]


def test_a_strategy_that_moved_is_followed_by_the_recovery(monkeypatch):
    """A refused strategy that closed the fingers is followed by opening them and raising the hand."""
    monkeypatch.setattr("waa.agents.scripted.strategies.lift", _up)
    p = _Pilot()

    def closes_then_fails():
        yield ("close_gripper", {}, "close")
        p.fingers_closed = True
        raise SkillFailed("slipped")

    calls, result = _drive(attempt(p, "lift the bowl", [("first", closes_then_fails), ("second", _works)]))
    assert result == "held"
    assert calls == ["close_gripper", "open_gripper", "move_tcp_delta", "close_gripper"]


def test_all_refused_lists_every_strategy(monkeypatch):
    """When every strategy fails, the error names each one with its reason, in order."""
    monkeypatch.setattr("waa.agents.scripted.strategies.lift", lambda p, h: iter(()))
    p = _Pilot()
    gen = attempt(p, "open the drawer", [("grip", _fails("too low")), ("hook", _fails("no gap"))])
    with pytest.raises(SkillFailed, match=r"to open the drawer was refused: 1\. grip: too low; 2\. hook"):
        _drive(gen)
    assert len(p.refused) == 2


def test_no_strategy_is_a_programming_error():
    """An empty strategy list is refused at once."""
    with pytest.raises(ValueError, match="no strategy given"):
        _drive(attempt(_Pilot(), "x", []))


def test_on_it_after_turning_the_stove_on_is_the_burner():
    """'turn on the stove and put the frying pan on it': 'it' is the stove (its burner), not a drawer."""
    from waa.agents.scripted.instruction import ObjectPhrase, parse_instruction
    from waa.agents.scripted.pilot import ScriptedPilot

    p = ScriptedPilot()
    p.reset("turn on the stove and put the frying pan on it")
    _, put = parse_instruction("turn on the stove and put the frying pan on it")
    p._prev_target = ObjectPhrase("stove")  # what the turn-on step records
    with pytest.raises(StopIteration) as stop:
        next(p._resolve_target(put))
    assert stop.value.value == "stove burner"
