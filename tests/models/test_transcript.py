"""The model-call record: images by content reference, rebuilt byte for byte; calls gathered per span."""

import base64

from waa.models.transcript import IMAGE_SCHEME, ModelCall, Transcript, active, image_refs, rebuild_messages


def request(png: bytes) -> dict:
    url = "data:image/png;base64," + base64.b64encode(png).decode()
    msgs = [
        {"role": "system", "content": "be brief"},
        {"role": "user", "content": [{"type": "text", "text": "hi"}, {"type": "image_url", "image_url": {"url": url}}]},
    ]
    return {"model": "m", "messages": msgs, "tools": [{"type": "function"}], "tool_choice": "auto"}


def test_images_become_references_and_come_back_exactly(tmp_path):
    """A data URL is stored once by content and the rebuilt messages equal the sent ones."""
    png = b"\x89PNG\r\n\x1a\nfake-bytes"
    req = request(png)
    call = ModelCall.sent("main", "m", None, req)
    (ref,) = image_refs(call.messages)
    assert call.messages[1]["content"][1]["image_url"]["url"] == IMAGE_SCHEME + ref and call.images[ref] == png
    (tmp_path / ref).parent.mkdir()
    (tmp_path / ref).write_bytes(png)
    assert rebuild_messages(call.messages, lambda rel: (tmp_path / rel).read_bytes()) == req["messages"]
    assert call.params == {"tool_choice": "auto"} and call.to_record(lambda t: "T1")["tools_ref"] == "T1"


def test_recording_collects_calls_only_inside_the_block():
    """Calls go to the active transcript while it records; usage is summed per role."""
    t = Transcript()
    assert active() is None
    with t.recording():
        assert active() is t
        for role, n in (("main", 10), ("imagination", 5), ("imagination", 7)):
            c = ModelCall.sent(role, "m", None, request(b"x"))
            c.usage = {"input_tokens": n}
            active().add(c)
    assert active() is None
    assert t.usage_by_role() == {"main": {"input_tokens": 10}, "imagination": {"input_tokens": 12}}
