"""Recorded requests resolved to training messages: prompt references, image references, fallbacks."""

import json

import pytest
from PIL import Image

from waa.traces.errors import RecordedDataError
from waa.traces.reader import EpisodeTrace
from waa.train.errors import ExportError
from waa.train.request import turn_request

TOOLS = [{"type": "function", "function": {"name": "close_gripper", "parameters": {"type": "object"}}}]


def write_trace(folder, turn_input, prompts=None, tool_sets=None):
    (folder / "canvas").mkdir(parents=True)
    Image.new("RGB", (8, 8)).save(folder / "canvas" / "turn_0001.png")
    ep = {
        "status": "finished",
        "task": "robosuite/lift",
        "init_index": 0,
        "tools": TOOLS,
        "system_prompt": "old sys",
        "prompts": prompts or {},
        "tool_sets": tool_sets or {},
    }
    (folder / "episode.json").write_text(json.dumps(ep))
    rec = {
        "turn": 1,
        "started_at": 0.0,
        "prompt": "ctx",
        "call": {"name": "close_gripper", "arguments": {}},
        "feedback": {"ok": True},
        "canvas": "canvas/turn_0001.png",
        "input": turn_input,
    }
    (folder / "turns.jsonl").write_text(json.dumps(rec) + "\n")
    return EpisodeTrace.open(folder)


def recorded(system=None, url="waa-image:canvas/turn_0001.png", ref="t1"):
    return {
        "messages": [
            {"role": "system", "content": system or {"$ref": "p1"}},
            {
                "role": "user",
                "content": [{"type": "text", "text": "TASK: x"}, {"type": "image_url", "image_url": {"url": url}}],
            },
        ],
        "tools_ref": ref,
        "rendered": True,
    }


def test_references_resolve(tmp_path):
    """The system prompt and tools come from episode.json, the image becomes a placeholder with its bytes."""
    trace = write_trace(tmp_path, recorded(), {"p1": "the system"}, {"t1": TOOLS})
    req = turn_request(trace, trace[0])
    assert req.messages[0] == {"role": "system", "content": "the system"}
    assert req.messages[1]["content"] == [{"type": "text", "text": "TASK: x"}, {"type": "image"}]
    assert [(i.name, i.data) for i in req.images] == [
        ("canvas/turn_0001.png", (tmp_path / "canvas" / "turn_0001.png").read_bytes())
    ]
    assert (req.tools, req.source, req.rendered, req.user_text()) == (TOOLS, "input", True, "TASK: x")


@pytest.mark.parametrize(
    ("turn_input", "prompts", "tool_sets", "error", "match"),
    [
        (recorded(), {}, {"t1": TOOLS}, ExportError, "prompt reference 'p1'"),
        (recorded(), {"p1": "s"}, {}, ExportError, "tools reference 't1'"),
        (recorded(url="waa-image:canvas/missing.png"), {"p1": "s"}, {"t1": TOOLS}, RecordedDataError, "missing"),
        (recorded(url="data:image/png;base64,AAAA"), {"p1": "s"}, {"t1": TOOLS}, ExportError, "not a waa-image"),
        (recorded(url="waa-image:../x.png"), {"p1": "s"}, {"t1": TOOLS}, RecordedDataError, "'..' is refused"),
        (recorded(url="waa-image:/etc/hostname"), {"p1": "s"}, {"t1": TOOLS}, RecordedDataError, "absolute"),
    ],
)
def test_broken_references_are_named(tmp_path, turn_input, prompts, tool_sets, error, match):
    """A dangling reference is an ExportError naming it; a missing or escaping image is refused by the resolver."""
    trace = write_trace(tmp_path, turn_input, prompts, tool_sets)
    with pytest.raises(error, match=match):
        turn_request(trace, trace[0])


def test_older_trace_falls_back_to_prompt_and_canvas(tmp_path):
    """Without a recorded input, the turn's prompt, Canvas and the episode's system prompt and tools are used."""
    trace = write_trace(tmp_path, None)
    req = turn_request(trace, trace[0])
    assert (req.source, req.user_text(), req.messages[0]["content"], len(req.images)) == ("prompt", "ctx", "old sys", 1)
