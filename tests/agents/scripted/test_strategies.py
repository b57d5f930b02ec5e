"""Strategies tried in turn: recovery between them, every refusal listed when all fail."""

import pytest

from waa.agents.scripted.skills import SkillFailed
from waa.agents.scripted.strategies import attempt


class _Pilot:
    refused: list[str]
    hand_quat = None
    view = None

    def __init__(self) -> None:
        self.refused = []


def _drive(gen):
    """Run a skill generator, answering every call with a refusal-free dummy; returns (calls, result)."""

    class _Fb:
        ok, data, message = True, {}, ""

    calls, result = [], None
    try:
        call = next(gen)
        while True:
            calls.append(call[0])
            call = gen.send(_Fb())
    except StopIteration as stop:
        result = stop.value
    return calls, result


def _fails(reason):
    def make():
        yield ("detect_region", {"query": "bowl"}, "look")
        raise SkillFailed(reason)

    return make


def _works():
    yield ("close_gripper", {}, "close")
    return "held"


def test_next_strategy_runs_after_a_refusal(monkeypatch):
    """When the first strategy fails, the fingers are opened before the second, whose result is returned."""
    monkeypatch.setattr("waa.agents.scripted.strategies.lift", lambda p, h: iter(()))
    p = _Pilot()
    calls, result = _drive(attempt(p, "lift the bowl", [("first", _fails("no grasp")), ("second", _works)]))
    assert result == "held" and calls == ["detect_region", "open_gripper", "close_gripper"]
    assert p.refused == ["lift the bowl — first: no grasp"]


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
