"""Tiny random-weight Qwen-VL models: real processors, tool-aware template, generation."""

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
    assert all(proc.tokenizer.convert_tokens_to_ids(t) != proc.tokenizer.unk_token_id for t in SPECIAL_TOKENS)


def test_template_lists_tools_and_one_image(folder):
    """The chat template writes every tool and one vision block per image part."""
    from transformers import AutoProcessor

    proc = AutoProcessor.from_pretrained(folder)
    text = proc.apply_chat_template(MESSAGES, tools=TOOLS, add_generation_prompt=True, tokenize=False)
    assert '"name": "detect_region"' in text
    assert text.count("<|image_pad|>") == 1
    assert text.rstrip().endswith("<|im_start|>assistant")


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
