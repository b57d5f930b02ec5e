"""Exact model inputs in traces: every request a local server received equals what the trace recorded."""

import json
from itertools import count

import pytest

from tests.agents.openai_server import Answer, FakeOpenAI, completion, error
from waa.episode import EpisodeConfig, ModelsConfig, PilotConfig, run_episode
from waa.episode.config import MainEndpoint
from waa.harness import HarnessConfig
from waa.traces import EpisodeTrace
from waa.workspace.control import ControlConfig


def model_episode(url: str, out, max_turns: int, timeout_s: float = 30.0) -> EpisodeConfig:
    return EpisodeConfig(
        task="robosuite/lift",
        init=2,
        out=str(out),
        pilot=PilotConfig("openai"),
        harness=HarnessConfig(control=ControlConfig(max_turns=max_turns)),
        models=ModelsConfig(
            main=MainEndpoint(model="test-model", base_url=url, timeout_s=timeout_s, max_retries=3, backoff_s=0.01),
        ),
    )


def is_imagination(req: dict) -> bool:
    return req["messages"][0]["content"].startswith("You are the Imagination Agent")


def recorded_requests(trace: EpisodeTrace) -> list[dict]:
    """Every model call of the trace, rebuilt as the request body that was sent."""
    out = []
    for t in trace:
        for c in t.model_calls:
            req = {"model": c["model"], "messages": trace.resolve_messages(c["messages"]), **c["params"]}
            if "tools_ref" in c:
                req["tools"] = trace.tools(c["tools_ref"])
            out.append(req)
    return out


def distinct(requests: list[dict]) -> list[dict]:
    """Requests without the repeats a retry sends."""
    out = []
    for r in requests:
        if not out or r != out[-1]:
            out.append(r)
    return out


def test_requests_equal_the_trace_and_malformed_replies_get_the_right_feedback(tmp_path):
    """Text and images of every request (main and Imagination) match the trace byte for byte; no-call and
    two-call replies are fed back as exactly that; an empty choices list and a non-JSON 200 are retried."""
    script = {
        1: [completion("OBSERVED: a cube. INTENT: look.")],
        2: [completion("two", [("open_gripper", {}), ("close_gripper", {})])],
        3: [Answer(body={"id": "x", "object": "chat.completion", "choices": []}), None],
        4: [Answer(raw=b"<html>502 Bad Gateway</html>"), None],
        5: [completion("INTENT: refine", [("imagine_action", {"instruction": "a little higher"})])],
        6: [completion("INTENT: stop", [("finish_task", {"success": False})])],
    }
    valid = {3: ("detect_region", {"query": "red cube"}), 4: ("locate_point", {"query": "red cube"})}
    turn = count(1)
    state = {"turn": 0, "queue": []}

    def respond(req: dict) -> Answer:
        if is_imagination(req):
            return completion("done", [("finish_imagination", {"status": "failed"})])
        if not state["queue"]:
            state["turn"] = next(turn)
            state["queue"] = list(script[state["turn"]])
        ans = state["queue"].pop(0)
        return ans if ans is not None else completion("INTENT: query", [valid[state["turn"]]])

    with FakeOpenAI(respond) as srv:
        r = run_episode(model_episode(srv.base_url, tmp_path, 10), on_turn=None, overwrite=True)
    assert srv.errors == [] and r.terminated_by == "finish_task"
    trace = EpisodeTrace.open(tmp_path)
    assert len(trace) == 6
    sent = distinct(srv.requests)
    assert recorded_requests(trace) == sent  # text byte for byte, images as the same data URLs
    main = [t.model_calls[0] for t in trace]
    assert all(c["role"] == "main" for c in main) and trace.turn(5).model_calls[1]["role"] == "imagination"
    assert [t.prompt for t in trace] == [
        req["messages"][1]["content"][0]["text"] for req in sent if not is_imagination(req)
    ]
    assert trace.turn(1).feedback["message"] == "your reply contained no function call; nothing was run"
    assert (
        trace.turn(2).feedback["message"].startswith("your reply made 2 function calls (open_gripper, close_gripper)")
    )
    later = trace.turn(3).prompt
    assert "no_function_call() -> failed: your reply contained no function call" in later
    assert "There is no tool named" not in later and "FORMAT NOTE" in trace.turn(2).prompt
    assert len(srv.requests) == len(sent) + 2  # the empty and the non-JSON answers were each retried once
    roles = trace.episode["usage_by_role"]
    assert roles["main"]["calls"] == 6 and roles["imagination"]["calls"] == 1
    assert (
        trace.episode["usage"]["input_tokens"] == roles["main"]["input_tokens"] + roles["imagination"]["input_tokens"]
    )
    assert trace.episode["system_prompt"] == sent[0]["messages"][0]["content"]


FAULTS = [
    error(429, "slow down", {"Retry-After": "0"}),
    completion("bad", [("detect_region", '{"query": ')]),
    error(500, "boom"),
    completion("junk", [("dance", {"style": "waltz"})]),
    Answer(stall=True),  # no answer until the client times out and asks again
    completion("nothing to call"),
    Answer(body={"id": "x", "object": "chat.completion", "choices": []}),
    completion("two", [("open_gripper", {}), ("open_gripper", {})]),
    Answer(raw=b"<html>proxy error</html>"),
    completion("ok", [("detect_region", {"query": "cube"})]),
]


@pytest.mark.parametrize("max_turns", [50])
def test_fault_cycle_for_a_whole_episode_ends_with_the_true_reason(tmp_path, max_turns, capsys):
    """A server cycling through every fault for 50 turns: no traceback, every turn traced, ended by the budget."""
    cycle = count()

    def respond(req: dict) -> Answer:
        return FAULTS[next(cycle) % len(FAULTS)]

    with FakeOpenAI(respond) as srv:
        r = run_episode(model_episode(srv.base_url, tmp_path, max_turns, timeout_s=1.0), on_turn=None, overwrite=True)
    out = capsys.readouterr()
    assert "Traceback" not in out.out + out.err
    assert r.terminated_by == "budget" and r.failure_reason.startswith(f"turn budget used ({max_turns}/{max_turns}")
    trace = EpisodeTrace.open(tmp_path)
    assert len(trace) == max_turns and trace.status == "finished"
    assert all(t.model_calls and t.model_calls[0]["role"] == "main" for t in trace)
    statuses = {t.call["status"] for t in trace}
    assert {"format_error", "refused", "ok"} <= statuses and "internal_error" not in statuses
    assert json.loads((tmp_path / "episode.json").read_text())["outcome"]["terminated_by"] == "budget"
