"""Dispatch: validated calls reach their handler; everything else becomes a refusal, never a crash."""

import pytest

from waa.tools import (
    Feedback,
    ToolDefinitionError,
    ToolRefusal,
    dispatch,
    imagination_registry,
    main_registry,
    run_tool,
    skill_registry,
)
from waa.workspace.references import References


class Recorder:
    """A handler that records what reached it (stands in for a tool that moves the robot)."""

    def __init__(self, moved=True):
        self.calls = []
        self.moved = moved

    def __call__(self, args):
        self.calls.append(args)
        return Feedback(ok=True, message="done", data={"n": len(self.calls)}, moved_robot=self.moved)


@pytest.fixture
def setup():
    reg = main_registry()
    refs = References()
    handlers = {name: Recorder(moved=reg[name].moves_robot) for name in reg.names()}
    for name in ("imagine_action", "consult_mmskill"):
        handlers.pop(name)
    reg.bind_all(handlers)
    return reg, refs, handlers


def test_valid_call_reaches_handler(setup):
    """A valid call is handed the typed arguments and its feedback is returned."""
    reg, refs, h = setup
    action = refs.add("action", payload={"plan": [1, 2]}, label="grasp")
    call, fb = run_tool(reg, "execute_action", f'{{"action_id": "{action.id}"}}', refs)
    assert fb.ok and fb.moved_robot and fb.data == {"n": 1}
    assert h["execute_action"].calls[0].action_id == action.id
    assert call.to_record() == {
        "name": "execute_action",
        "arguments": {"action_id": action.id},
        "raw_arguments": f'{{"action_id": "{action.id}"}}',
        "class": "execution",
        "error": None,
        "status": "ok",
        "traceback": None,
    }


@pytest.mark.parametrize(
    ("name", "raw", "expected"),
    [
        ("teleport", {}, "There is no tool named 'teleport'"),
        ("execute_actoin", {}, "Did you mean execute_action?"),
        ("execute_action", "{action_id: action_1}", "not valid JSON"),
        ("execute_action", {"action_id": 7}, "'action_id' must be a string, got a number 7"),
        ("execute_action", {"action_id": "action_3"}, "action_3 does not exist"),
        (
            "move_tcp_delta",
            {"axis": "vertical", "end": [1.0, float("nan")]},
            "'end[1]' must be a finite number",
        ),
        ("rotate_tcp_delta", {"angle_deg": -30}, "must be between -10 and 10, got -30"),
    ],
)
def test_bad_calls_never_reach_handler(setup, name, raw, expected):
    """Unknown tools, bad JSON, bad types, unknown ids and out-of-range values are refused; nothing moves."""
    reg, refs, h = setup
    call, fb = run_tool(reg, name, raw, refs)
    assert not fb.ok and not fb.moved_robot
    assert expected in fb.message and call.error == fb.message
    assert all(not r.calls for r in h.values())


def test_wrong_kind_and_expired_ids_are_refused(setup):
    """A seed id where an action is needed, or an action after the robot moved, is refused with the reason."""
    reg, refs, h = setup
    seed = refs.add("seed", payload=None, label="top-down")
    fb = dispatch(reg, "execute_action", {"action_id": seed.id}, refs)
    assert not fb.ok and "is a grasp seed, but execute_action needs an action id" in fb.message
    assert "preview_grasp" in fb.message
    action = refs.add("action", payload=None)
    refs.advance()  # the robot moved
    fb = dispatch(reg, "execute_action", {"action_id": action.id}, refs)
    assert not fb.ok and "has expired" in fb.message
    assert not h["execute_action"].calls


def test_optional_reference_argument_is_checked(setup):
    """An optional id argument (within_region_id) is checked when present."""
    reg, refs, h = setup
    fb = dispatch(reg, "detect_region", {"query": "bowl", "within_region_id": "region_9"}, refs)
    assert not fb.ok and "region_9 does not exist" in fb.message
    assert dispatch(reg, "detect_region", {"query": "bowl"}, refs).ok


def test_no_agent_configured_messages():
    """imagine_action and consult_mmskill say clearly that no agent is configured."""
    reg = main_registry()
    fb = dispatch(reg, "imagine_action", {"instruction": "check the fingers"})
    assert not fb.ok and "no Imagination Agent is configured" in fb.message
    fb = dispatch(reg, "consult_mmskill", {"skill_id": "pick_place"})
    assert not fb.ok and "no Skill Agent" in fb.message


def test_unbound_tool_is_refused():
    """A tool without a handler answers that it is not available."""
    fb = dispatch(main_registry(), "open_gripper", {})
    assert not fb.ok and "no handler is bound" in fb.message


def test_handler_refusal_and_crash_become_feedback(monkeypatch):
    """Outside strict mode a ToolRefusal and an unexpected exception come back as feedback; the crash is an
    internal error with its traceback, never a refusal."""
    monkeypatch.delenv("WAA_STRICT", raising=False)
    reg = main_registry()

    def refuse(args):
        raise ToolRefusal("the plan collides with the table")

    def crash(args):
        raise RuntimeError("boom")

    reg.bind("preview_grasp", refuse)
    reg.bind("execute_action", crash)
    fb = dispatch(reg, "preview_grasp", {"seed_id": "seed_1"})
    assert not fb.ok and fb.message == "preview_grasp: the plan collides with the table"
    fb = dispatch(reg, "execute_action", {"action_id": "action_1"})
    assert not fb.ok and "RuntimeError: boom" in fb.message and fb.moved_robot  # may have moved part-way
    call, _ = run_tool(reg, "execute_action", {"action_id": "action_1"})
    assert call.status == "internal_error" and "RuntimeError: boom" in call.traceback
    with pytest.raises(RuntimeError, match="boom"):
        run_tool(reg, "execute_action", {"action_id": "action_1"}, reraise=True)
    monkeypatch.setenv("WAA_STRICT", "1")
    with pytest.raises(RuntimeError, match="boom"):
        run_tool(reg, "execute_action", {"action_id": "action_1"})


def test_binding_unknown_tool_is_a_wiring_error():
    """Binding a name the registry lacks raises at wiring time."""
    with pytest.raises(ToolDefinitionError, match="has no tool 'shift_preview'"):
        main_registry().bind("shift_preview", lambda a: Feedback(True, ""))


_ALL_REGS = (main_registry, imagination_registry, skill_registry)
_WRONG = {"string": 5, "number": "five", "integer": "five", "boolean": "yes", "enum": 5}


def _cases():
    for make in _ALL_REGS:
        for d in make():
            for spec in d.specs:
                yield make, d.name, spec


@pytest.mark.parametrize(("make", "tool", "spec"), list(_cases()), ids=lambda x: getattr(x, "name", str(x)))
def test_every_argument_of_every_tool_rejects_wrong_type(make, tool, spec):
    """For every argument of every tool, a wrong type is refused with its name and reaches no handler."""
    reg = make()
    rec = Recorder(moved=True)
    reg.bind(tool, rec)
    refs = References()
    example = dict(reg[tool].example)
    for name, _, kind in reg[tool].ref_args(reg[tool].validate(example)):
        example[name] = refs.add(kind, None).id  # the example's ids become valid references
    bad = {**example, spec.name: _WRONG.get(spec.kind, "not an array")}
    call, fb = run_tool(reg, tool, bad, refs)
    assert not fb.ok and not fb.moved_robot and f"'{spec.name}' must be" in fb.message
    assert not rec.calls
    if spec.ref_kind:  # an unknown id of the right kind is refused too
        bad = {**example, spec.name: f"{spec.ref_kind}_999"}
        fb = dispatch(reg, tool, bad, refs)
        assert not fb.ok and f"{spec.ref_kind}_999 does not exist" in fb.message and not rec.calls
    fb = dispatch(reg, tool, example, refs)  # the example itself goes through
    assert fb.ok and rec.calls
