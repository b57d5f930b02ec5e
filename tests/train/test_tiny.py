"""Tiny random-weight Qwen-VL models: real processors, tool-aware template, generation."""

import json

import pytest
from PIL import Image

from waa.train.errors import TinyModelError
from waa.train.tiny import FAMILIES, SPECIAL_TOKENS, TinyModelConfig, build_tiny_model

TOOLS = [{"type": "function", "function": {"name": "detect_region", "parameters": {"type": "object"}}}]
MESSAGES = [
    {"role": "system", "content": "You pilot a robot."},
    {"role": "user", "content": [{"type": "text", "text": "TASK: lift the cube"}, {"type": "image"}]},
]


@pytest.fixture(scope="module", params=FAMILIES)
def folder(request, tmp_path_factory):
    return build_tiny_model(tmp_path_factory.mktemp(request.param), TinyModelConfig(family=request.param))


def test_processor_is_a_multimodal_processor(folder):
    """AutoProcessor loads a real processor (not a bare tokenizer) with an image processor."""
    from transformers import AutoProcessor, ProcessorMixin

    proc = AutoProcessor.from_pretrained(folder)
    assert isinstance(proc, ProcessorMixin)
    assert proc.image_processor is not None
    ids = [proc.tokenizer.convert_tokens_to_ids(t) for t in SPECIAL_TOKENS]
    assert len(set(ids)) == len(SPECIAL_TOKENS) and proc.tokenizer.convert_ids_to_tokens(ids) == list(SPECIAL_TOKENS)
    text = 'TASK: lift the red cube\n<tool_call>\n{"name": "move_tcp_delta", "arguments": {"end": [163.81, 480.62]}}'
    assert proc.tokenizer.decode(proc.tokenizer(text)["input_ids"]) == text  # the tokenizer class it loads as


def test_template_lists_tools_and_one_image(folder):
    """The chat template writes every tool and one vision block per image part; Qwen3.5's opens an empty think block."""
    from transformers import AutoProcessor

    proc = AutoProcessor.from_pretrained(folder)
    text = proc.apply_chat_template(MESSAGES, tools=TOOLS, add_generation_prompt=True, tokenize=False)
    assert '"name": "detect_region"' in text
    assert text.count("<|image_pad|>") == 1
    thinking = json.loads((folder / "config.json").read_text())["model_type"] == "qwen3_5"
    think = "<think>\n\n</think>\n\n" if thinking else ""
    assert text.endswith("<|im_start|>assistant\n" + think)


def test_model_generates_from_image_and_text(folder):
    """The model loads from the folder and generates tokens for an image + text prompt."""
    from transformers import AutoModelForImageTextToText, AutoProcessor

    proc = AutoProcessor.from_pretrained(folder)
    model = AutoModelForImageTextToText.from_pretrained(folder)
    text = proc.apply_chat_template(MESSAGES, tools=TOOLS, add_generation_prompt=True, tokenize=False)
    enc = proc(text=[text], images=[Image.new("RGB", (200, 160), (200, 30, 30))], return_tensors="pt")
    out = model.generate(**enc, max_new_tokens=4, do_sample=False)
    assert out.shape[1] > enc["input_ids"].shape[1]


def test_unknown_family_is_refused():
    """An unknown family names the valid ones."""
    with pytest.raises(TinyModelError, match="qwen2_5_vl"):
        TinyModelConfig(family="llava")
