"""The served tiny model pilots a real episode through `transformers serve` and the `openai` pilot."""

import json

import pytest

from tests.train.conftest import run_waa
from tests.train.served import served_messages
from waa.traces.reader import EpisodeTrace
from waa.train.errors import ServeError
from waa.train.serve import LocalServer

TURNS = 2


@pytest.fixture(scope="module")
def server(tiny_model):
    with LocalServer(tiny_model) as srv:
        yield srv


def test_served_model_answers_with_image_and_tools(server, tiny_model, lift_run):
    """A chat completion with a Canvas image and tools comes back over real HTTP (openai SDK)."""
    import base64

    import openai

    canvas = base64.b64encode((lift_run / "canvas" / "turn_0001.png").read_bytes()).decode()
    tools = json.loads((lift_run / "episode.json").read_text())["tools"]
    client = openai.OpenAI(base_url=server.base_url, api_key="EMPTY")
    reply = client.chat.completions.create(
        model=str(tiny_model),
        messages=[
            {
                "role": "user",
                "content": [
                    {"type": "text", "text": "TASK: lift the red cube"},
                    {"type": "image_url", "image_url": {"url": f"data:image/png;base64,{canvas}"}},
                ],
            }
        ],
        tools=tools,
        max_tokens=8,
    )
    assert reply.usage.prompt_tokens > 100  # tools and image tokens counted, not just the text
    assert reply.choices[0].message.content is not None


def test_served_prompt_is_the_training_prompt(server, tiny_model, dataset):
    """For a training example's messages and tools, the server's prompt has exactly the tokens waa train encodes
    (the same chat template, tools block and image tokens)."""

    import openai
    from transformers import AutoProcessor

    from waa.train.dataset import load_split
    from waa.train.encode import _rgb, prompt_text

    processor = AutoProcessor.from_pretrained(tiny_model)
    client = openai.OpenAI(base_url=server.base_url, api_key="EMPTY")
    for row in list(load_split(str(dataset), "train"))[:2]:
        messages = served_messages(row)
        reply = client.chat.completions.create(
            model=str(tiny_model), messages=messages, tools=json.loads(row["tools"]), max_tokens=1
        )
        encoded = processor(text=[prompt_text(processor, row)], images=_rgb(row["images"]), return_tensors="pt")
        assert reply.usage.prompt_tokens == encoded["input_ids"].shape[1]


def test_served_model_pilots_an_episode(server, tiny_model, tmp_path):
    """Whatever the random model says, the episode ends cleanly by its turn budget with a full trace."""
    cfg, out = tmp_path / "episode.json", tmp_path / "run"
    flags = ["--pilot", "openai", "--base-url", server.base_url, "--model", str(tiny_model)]
    r = run_waa(
        "run",
        "robosuite/lift",
        *flags,
        "--imagination-model",
        "none",
        "--max-turns",
        str(TURNS),
        "--save-config",
        str(cfg),
    )
    assert r.returncode == 0, r.stderr[-2000:]
    doc = json.loads(cfg.read_text())
    doc["models"]["main"]["max_tokens"] = 32  # random weights never stop on their own
    cfg.write_text(json.dumps(doc))
    r = run_waa("run", "--config", str(cfg), "--out", str(out))
    assert r.returncode == 1, r.stdout[-2000:] + r.stderr[-2000:]  # a failed episode, not a crash
    trace = EpisodeTrace.open(out)
    assert trace.status == "finished" and trace.episode["outcome"]["terminated_by"] == "budget"
    assert len(trace) == TURNS
    for t in trace:
        main = [c for c in t.model_calls if c["role"] == "main"]
        assert len(main) == 1 and main[0]["error"] is None and main[0]["reply"] is not None


def test_missing_model_folder_is_refused(tmp_path):
    """A folder without config.json is refused before a process starts."""
    with pytest.raises(ServeError, match="not a local model folder"):
        LocalServer(tmp_path)
