"""SFT samples: a turn as the pair what-the-pilot-saw / what-it-did."""

from tests.traces.fakes import turn_kwargs
from waa.tools import main_registry
from waa.traces import EpisodeTrace, EpisodeWriter, sft_sample, sft_samples


def test_sample_pairs_observation_and_call(tmp_path, info):
    """A sample holds the system prompt, tools, prompt, Canvas and the validated call."""
    info.tools = main_registry().openai_tools()
    w = EpisodeWriter(tmp_path, info)
    w.record_turn(**turn_kwargs(1))
    w.record_turn(**(turn_kwargs(2) | {"feedback": {"ok": False, "message": "refused"}}))
    w.finish(success=True)
    trace = EpisodeTrace.open(tmp_path)
    s = sft_sample(trace, trace[0])
    assert s["system"] == "You are the robot." and len(s["tools"]) == 14
    assert s["prompt"] == "TASK: lift the cube\nturn 1" and s["image"].endswith("canvas/turn_0001.png")
    assert s["response"]["tool_call"] == {"name": "rotate_tcp_delta", "arguments": {"angle_deg": 5.0}}
    assert s["meta"]["episode_success"] is True
    assert [x["meta"]["turn"] for x in sft_samples(trace, only_ok=True)] == [1]
