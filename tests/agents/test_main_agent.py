"""The `openai` pilot over real HTTP: a scripted model behind a local server drives whole episodes."""

from __future__ import annotations

import json
from dataclasses import replace
from typing import Any

import numpy as np
import pytest

from tests.agents.openai_server import Answer, FakeOpenAI, completion, error, images_of, text_of
from waa.agents.main_agent import NO_CALL, SEVERAL_CALLS, OpenAIPilot
from waa.agents.pilot import Pilot, PilotAction, PilotView, make_pilot, register_pilot
from waa.episode.loop import run_task
from waa.models.client import ChatBackend
from waa.models.config import ModelConfig
from waa.traces import EpisodeTrace


@register_pilot("bridge")
class Bridge(Pilot):
    """Test side: hands the server the PilotView the `openai` pilot is answering, and asks the scripted
    pilot for the real decision (fed the feedback of its own previous call, not of injected faults)."""

    name = "bridge"

    def __init__(self, inner: OpenAIPilot) -> None:
        self.inner = inner
        self.scripted = make_pilot("scripted")
        self.view: PilotView | None = None
        self.real_feedback = None
        self.prev_real = False
        self.decisions: dict[int, PilotAction] = {}

    def reset(self, instruction: str) -> None:
        self.inner.reset(instruction)
        self.scripted.reset(instruction)

    def act(self, view: PilotView) -> PilotAction:
        if self.prev_real:
            self.real_feedback = view.feedback
        self.prev_real = False
        self.view = view
        return self.inner.act(view)

    def decide(self) -> PilotAction:
        """The scripted decision of the current turn (once per turn, whatever the retries)."""
        v = self.view
        if v.turn not in self.decisions:
            self.decisions[v.turn] = self.scripted.act(replace(v, feedback=self.real_feedback))
        self.prev_real = True
        return self.decisions[v.turn]

    def describe(self) -> dict[str, Any]:
        return self.inner.describe()

    def close(self) -> None:
        self.inner.close()


def check_request(req: dict, view: PilotView) -> None:
    """The request really carries this turn's Canvas (PNG, pixel-exact), the tools and the context."""
    imgs = images_of(req)
    assert len(imgs) == 1, f"{len(imgs)} images in one request (earlier Canvases must not be resent)"
    assert np.array_equal(imgs[0], view.canvas.image)
    assert [t["function"]["name"] for t in req["tools"]] == [t["function"]["name"] for t in view.tools]
    text = text_of(req)
    assert view.context in text and view.instruction in text and view.coordinate_text in text
    assert [m["role"] for m in req["messages"]] == ["system", "user"]


def prompt_tokens(req: dict) -> int:
    return len(json.dumps(req)) // 100  # deterministic, so the episode total can be checked


def scripted_server(bridge: Bridge, faults: dict[int, list[Answer | str]]):
    """Responder: per turn, first the listed faults (Answers, or a kind of malformed reply), then the decision."""
    pending: dict[int, list] = {k: list(v) for k, v in faults.items()}
    reported: list[int] = []

    def respond(req: dict) -> Answer:
        view = bridge.view
        check_request(req, view)
        todo = pending.get(view.turn)
        n = prompt_tokens(req)
        reported.append(n)
        if todo:
            f = todo.pop(0)
            if isinstance(f, Answer):
                reported.pop()  # a failed attempt reports no usage
                return f
            bad = {
                "no_call": completion("OBSERVED: nothing.\nINTENT: think.", None, n, 5),
                "two_calls": completion("two", [("open_gripper", "{}"), ("close_gripper", "{}")], n, 5),
                "bad_json": completion("bad", [("detect_region", '{"query": "cube"')], n, 5),
                "unknown_tool": completion("?", [("grab_cube", "{}")], n, 5),
            }[f]
            return bad
        a = bridge.decide()
        args = a.arguments if isinstance(a.arguments, str) else json.dumps(a.arguments)
        text = f"OBSERVED: turn {view.turn}.\nINTENT: {a.name}."
        if view.turn % 2 == 0:  # every other decision arrives as <tool_call> text
            body = json.dumps({"name": a.name, "arguments": json.loads(args)})
            return completion(f"{text}\n<tool_call>{body}</tool_call>", None, n, 7)
        return completion(text, [(a.name, args)], n, 7)

    return respond, reported


def openai_pilot(url: str, waits: list | None = None, **kw) -> OpenAIPilot:
    cfg = ModelConfig(model="scripted-test", base_url=url, backoff_s=0.01, **kw)
    return OpenAIPilot(cfg, backend=ChatBackend(cfg, sleep=(waits if waits is not None else []).append))


def test_lift_episode_through_the_openai_backend_with_faults(tmp_path):
    """robosuite/lift succeeds through real HTTP despite malformed replies, a 429 and a 500, all traced."""
    waits: list[float] = []
    bridge = Bridge(None)  # inner set below, once the server URL is known
    faults = {
        1: ["no_call"],
        2: ["two_calls"],
        3: [error(429, "rate", {"Retry-After": "2"}), "bad_json"],
        4: ["unknown_tool"],
        6: [error(500)],
    }
    respond, reported = scripted_server(bridge, faults)
    with FakeOpenAI(respond) as srv:
        bridge.inner = openai_pilot(srv.base_url, waits)
        r = run_task("robosuite/lift", 4, bridge, tmp_path)
    assert srv.errors == []
    assert r.success, r.failure_reason
    trace = EpisodeTrace.open(tmp_path)
    names = [t.call["name"] for t in trace]
    assert names[:4] == [NO_CALL, SEVERAL_CALLS, "detect_region", "grab_cube"]
    assert trace.turn(3).call["error"] and "not valid JSON" in trace.turn(3).call["error"]
    assert "There is no tool named 'grab_cube'" in trace.turn(4).feedback["message"]
    assert not any(t.feedback["ok"] for t in list(trace)[:4]) and not any(t.feedback["moved_robot"] for t in trace[:4])
    assert trace.turn(2).call["raw_arguments"]["calls"][1]["name"] == "close_gripper"
    assert all(t.usage.get("format_errors") == (1 if t.turn <= 4 else 0) for t in trace)
    assert "FORMAT NOTE" in text_of(srv.requests[1]) and "FORMAT NOTE" not in text_of(srv.requests[-1])
    assert 2.0 in waits and len(waits) == 2  # the 429's Retry-After, then the 500's backoff
    assert "execute_action" in names and "close_gripper" in names
    # usage: what the server reported, summed per episode (and in episode.json)
    assert r.usage["input_tokens"] == sum(reported) and r.usage["model_calls"] == len(trace)
    assert trace.episode["usage"]["input_tokens"] == sum(reported)
    assert all(t.pilot_output and t.pilot_output.startswith("OBSERVED") for t in trace[4:])


def test_endpoint_down_mid_episode_fails_with_reason_and_keeps_the_trace(tmp_path):
    """The endpoint dies after two turns: the episode is recorded as failed with the reason; turns stay."""
    bridge = Bridge(None)
    respond, _ = scripted_server(bridge, {})

    def dying(req: dict) -> Answer:
        if bridge.view.turn >= 3:
            return error(503, "overloaded")
        return respond(req)

    with FakeOpenAI(dying) as srv:
        bridge.inner = openai_pilot(srv.base_url, max_retries=2)
        r = run_task("robosuite/lift", 1, bridge, tmp_path)
    assert not r.success and r.terminated_by == "pilot_error"
    assert "stayed unavailable after 3 attempts" in r.failure_reason and "overloaded" in r.failure_reason
    trace = EpisodeTrace.open(tmp_path)
    assert trace.status == "finished" and trace.success is False and len(trace) == 2
    assert trace.episode["failure_reason"] == r.failure_reason


def test_make_pilot_openai_needs_a_model(monkeypatch):
    """`make_pilot('openai')` without a model name says which flag / variable to set."""
    monkeypatch.delenv("WAA_MODEL", raising=False)
    with pytest.raises(ValueError, match="--model"):
        make_pilot("openai")
