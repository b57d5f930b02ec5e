"""The model backend over real HTTP: tool-call parsing, retries, timeouts, usage, images, keys."""

import numpy as np
import pytest

from tests.agents.openai_server import Answer, FakeOpenAI, closed_port_url, completion, error, images_of
from waa.models.client import ChatBackend, EndpointError, retry_after_s
from waa.models.config import ModelConfig, ModelConfigError
from waa.models.tool_calls import text_calls

MSG = [{"role": "user", "content": "hi"}]


def backend(url: str, waits: list, **kw) -> ChatBackend:
    cfg = ModelConfig(model="test-model", base_url=url, backoff_s=0.01, **kw)
    return ChatBackend(cfg, sleep=waits.append)


def sequence(*answers: Answer):
    it = iter(answers)
    return lambda req: next(it)


def test_native_tool_call_and_usage_from_server():
    """A native tool call is parsed; usage equals what the server reported, and cost follows the prices."""
    with FakeOpenAI(lambda r: completion("OBSERVED: x", [("open_gripper", "{}")], 1234, 56)) as srv:
        b = ChatBackend(ModelConfig(model="m", base_url=srv.base_url, price_in=2.0, price_out=8.0))
        r = b.complete(MSG, [{"type": "function", "function": {"name": "open_gripper", "parameters": {}}}])
        assert [c.name for c in r.calls] == ["open_gripper"] and r.calls[0].source == "native"
        assert r.usage["input_tokens"] == 1234 and r.usage["output_tokens"] == 56
        assert r.usage["cost_usd"] == pytest.approx((1234 * 2 + 56 * 8) / 1e6)
        b.complete(MSG)
        assert b.meter.totals()["input_tokens"] == 2468 and b.meter.calls == 2
        assert srv.requests[0]["tools"][0]["function"]["name"] == "open_gripper"


def test_tool_call_written_as_text_is_parsed():
    """`<tool_call>{json}</tool_call>` text from a server without a tool parser becomes a call."""
    text = 'OBSERVED: cube.\nINTENT: find it.\n<tool_call>{"name": "detect_region", "arguments": {"query": "cube"}}'
    text += "</tool_call>"
    with FakeOpenAI(lambda r: completion(text)) as srv:
        r = ChatBackend(ModelConfig(model="m", base_url=srv.base_url)).complete(MSG)
    assert len(r.calls) == 1 and r.calls[0].source == "text"
    assert r.calls[0].name == "detect_region" and r.calls[0].arguments == {"query": "cube"}
    assert "<tool_call>" not in r.text and r.text.startswith("OBSERVED")


def test_text_blocks_malformed_and_several():
    """Bad JSON in a block keeps the name and an error; two blocks give two calls."""
    _, calls = text_calls('<tool_call>{"name": "execute_action", "arguments": {"action_id": </tool_call>')
    assert calls[0].name == "execute_action" and "not valid JSON" in calls[0].error
    _, calls = text_calls('<tool_call>{"name": "a"}</tool_call> <tool_call>{"name": "b", "arguments": {}}</tool_call>')
    assert [c.name for c in calls] == ["a", "b"] and all(c.error is None for c in calls)


def test_429_with_retry_after_then_success():
    """A 429 with Retry-After: 3 waits exactly what the server asked, then succeeds."""
    waits = []
    answers = sequence(error(429, "slow down", {"Retry-After": "3"}), completion("ok", [("open_gripper", "{}")]))
    with FakeOpenAI(answers) as srv:
        r = backend(srv.base_url, waits).complete(MSG)
    assert waits == [3.0] and r.usage["attempts"] == 2 and r.calls[0].name == "open_gripper"


def test_500_then_success_backs_off():
    """Two 500s are retried with doubling backoff; the third attempt's answer is returned."""
    waits = []
    with FakeOpenAI(sequence(error(500), error(503), completion("fine"))) as srv:
        r = backend(srv.base_url, waits).complete(MSG)
    assert waits == [0.01, 0.02] and r.text == "fine" and r.usage["attempts"] == 3


def test_client_error_is_not_retried():
    """A 400 is a clear EndpointError at once (no retries)."""
    waits = []
    with FakeOpenAI(lambda r: error(400, "bad image")) as srv, pytest.raises(EndpointError, match="bad image"):
        backend(srv.base_url, waits).complete(MSG)
    assert waits == []


def test_stalled_response_times_out_and_is_retried():
    """An answer that stalls past the per-call timeout is abandoned and retried."""
    waits = []
    stalled = Answer(stall=True, body=completion("late").body)  # held until the client gives up on it
    with FakeOpenAI(sequence(stalled, completion("in time"))) as srv:
        r = backend(srv.base_url, waits, timeout_s=0.3).complete(MSG)
    assert r.text == "in time" and len(waits) == 1 and len(srv.requests) == 2


def test_endpoint_down_raises_pilot_error():
    """Nothing listening: after the retries, an EndpointError names the endpoint and the cause."""
    waits = []
    url = closed_port_url()
    with pytest.raises(EndpointError, match="stayed unavailable after 3 attempts") as e:
        backend(url, waits, max_retries=2).complete(MSG)
    assert url in str(e.value) and len(waits) == 2


def test_image_part_round_trips_and_resizes():
    """The Canvas goes out as a lossless PNG data URL; image_max_side downsizes it."""
    img = (np.arange(60 * 80 * 3) % 251).astype(np.uint8).reshape(60, 80, 3)
    with FakeOpenAI(lambda r: completion("x")) as srv:
        b = ChatBackend(ModelConfig(model="m", base_url=srv.base_url))
        b.complete([{"role": "user", "content": [{"type": "text", "text": "see"}, b.image_part(img)]}])
        assert np.array_equal(images_of(srv.requests[0])[0], img)
        small = ChatBackend(ModelConfig(model="m", base_url=srv.base_url, image_max_side=64, image_format="jpeg"))
        small.complete([{"role": "user", "content": [small.image_part(img)]}])
        assert images_of(srv.requests[1])[0].shape == (48, 64, 3)


def test_retry_after_forms():
    """Retry-After in seconds and retry-after-ms are read; garbage is ignored."""
    assert retry_after_s({"retry-after": "2"}) == 2.0
    assert retry_after_s({"retry-after-ms": "1500"}) == 1.5
    assert retry_after_s({"retry-after": "soon"}) is None
    assert retry_after_s(None) is None


def test_api_key_resolution(monkeypatch):
    """Keys: named variable, then WAA_API_KEY, GEMINI_API_KEY for Gemini, OPENAI_API_KEY; local needs none."""
    for v in ("WAA_API_KEY", "GEMINI_API_KEY", "OPENAI_API_KEY", "MY_KEY"):
        monkeypatch.delenv(v, raising=False)
    gem = ModelConfig(model="g", base_url="https://generativelanguage.googleapis.com/v1beta/openai/")
    with pytest.raises(ModelConfigError, match="GEMINI_API_KEY"):
        gem.resolve_api_key()
    monkeypatch.setenv("GEMINI_API_KEY", "g-key")
    assert gem.resolve_api_key() == "g-key"
    assert ModelConfig(model="q", base_url="http://127.0.0.1:8000/v1").resolve_api_key() == "EMPTY"
    with pytest.raises(ModelConfigError, match="MY_KEY"):
        ModelConfig(model="q", api_key_env="MY_KEY").resolve_api_key()
    monkeypatch.setenv("MY_KEY", "k")
    assert ModelConfig(model="q", api_key_env="MY_KEY").resolve_api_key() == "k"
    described = ModelConfig(model="q", api_key_env="MY_KEY").describe()  # the variable's name, never its value
    assert [k for k in described if "key" in k] == ["api_key_env"] and "k" not in described.values()
    monkeypatch.delenv("WAA_MODEL", raising=False)
    with pytest.raises(ModelConfigError, match="WAA_MODEL"):
        ModelConfig.from_env(None)


def test_max_tokens_renamed_once_when_the_model_asks():
    """A 400 asking for max_completion_tokens is answered by resending with that field, once."""
    msg = "Unsupported parameter: 'max_tokens'. Use 'max_completion_tokens' instead."
    with FakeOpenAI(sequence(error(400, msg), completion("ok"))) as srv:
        r = backend(srv.base_url, []).complete(MSG)
    assert r.text == "ok" and "max_tokens" in srv.requests[0] and "max_tokens" not in srv.requests[1]
    assert srv.requests[1]["max_completion_tokens"] == 4096


def test_a_role_over_main_takes_what_it_leaves_unset():
    """over(): main's settings fill a role's gaps, except main's key variable for another URL and main's prices
    for another model; resolved() fills the defaults and insists on a model."""
    main = ModelConfig(model="s", base_url="http://a/v1", api_key_env="A_KEY", timeout_s=7, price_in=1, price_out=2)
    same = ModelConfig().over(main)
    assert (same.model, same.api_key_env, same.timeout_s, same.price_in) == ("s", "A_KEY", 7, 1)
    other = ModelConfig(model="t", base_url="http://b/v1").over(main).resolved()
    assert (other.base_url, other.api_key_env, other.timeout_s, other.price_in) == ("http://b/v1", None, 7, None)
    assert (other.max_retries, other.max_tokens, other.image_format) == (4, 4096, "png")
    with pytest.raises(ModelConfigError, match="no model name: pass --model NAME"):
        ModelConfig(base_url="http://b/v1").resolved()
    with pytest.raises(ModelConfigError, match=r"max_tokens must be >= 16 \(or 0 for no limit\), got 8"):
        ModelConfig(max_tokens=8)


def test_max_tokens_zero_sends_no_limit():
    """max_tokens 0 leaves the field out of the request; unset sends the default 4096."""
    seen: list[dict] = []

    def responder(req: dict):
        seen.append(req)
        return completion("ok")

    with FakeOpenAI(responder) as srv:
        ChatBackend(ModelConfig(model="m", base_url=srv.base_url, max_tokens=0)).complete(MSG)
        ChatBackend(ModelConfig(model="m", base_url=srv.base_url)).complete(MSG)
    assert "max_tokens" not in seen[0] and seen[1]["max_tokens"] == 4096
