"""Encoding: labels are -100 on every token outside the target tool call."""

import pytest

from waa.train.encode import IGNORE, ToolCallCollator, encode_row, end_of_turn


@pytest.fixture(scope="module")
def processor(tiny_model):
    from transformers import AutoProcessor

    return AutoProcessor.from_pretrained(tiny_model)


@pytest.fixture(scope="module")
def data(dataset):
    from datasets import load_from_disk

    return load_from_disk(str(dataset / "hf"))["train"]


def test_only_the_target_is_labelled(processor, data):
    """The labelled tokens decode to exactly the target call and the end-of-turn token; the rest is -100."""
    for row in data:
        enc = encode_row(processor, row)
        labels, ids = enc["labels"], enc["input_ids"]
        mask = labels != IGNORE
        first = int(mask.nonzero()[0])
        assert bool(mask[first:].all()) and not bool(mask[:first].any())  # one block, at the end
        assert (labels[mask] == ids[mask]).all()
        text = processor.tokenizer.decode(ids[mask], skip_special_tokens=False)
        assert text == row["target"] + end_of_turn(processor.tokenizer)
        image_id = processor.tokenizer.convert_tokens_to_ids("<|image_pad|>")
        assert not bool((ids[mask] == image_id).any())


def test_collator_pads_labels_with_ignore(processor, data):
    """A batch of two rows of different lengths pads ids with the pad token and labels with -100."""
    batch = ToolCallCollator(processor)([data[0], data[1]])
    lengths = batch["attention_mask"].sum(dim=1)
    short = int(lengths.argmin())
    assert lengths[0] != lengths[1]
    assert bool((batch["labels"][short, int(lengths[short]) :] == IGNORE).all())
    assert batch["pixel_values"].shape[0] == int(batch["image_grid_thw"].prod(dim=1).sum())


def test_waa_template_is_installed_whatever_the_checkpoint_ships(tiny_model):
    """A checkpoint's own template (tool-aware or not) is replaced by waa's variant for its model type."""
    from transformers import AutoProcessor

    from waa.train.chat_template import chat_template
    from waa.train.encode import install_template

    processor = AutoProcessor.from_pretrained(tiny_model)
    processor.chat_template = "{% for m in messages %}<|im_start|>{{ m.role }}<|im_end|>{% endfor %}"
    assert install_template(processor, "qwen2_5_vl") == "chatml"
    assert processor.chat_template == processor.tokenizer.chat_template == chat_template("chatml")
    tools = [{"type": "function", "function": {"name": "close_gripper", "parameters": {"type": "object"}}}]
    text = processor.apply_chat_template([{"role": "user", "content": "x"}], tools=tools, tokenize=False)
    assert "close_gripper" in text
    assert install_template(processor, "qwen3_5") == "chatml_no_think"
    text = processor.apply_chat_template([{"role": "user", "content": "x"}], add_generation_prompt=True, tokenize=False)
    assert text.endswith("<|im_start|>assistant\n<think>\n\n</think>\n\n")
