"""LoRA targets: every linear layer of the language model, nothing of the vision tower or projector."""

import re

import pytest

from waa.train.config import TrainConfig
from waa.train.errors import TrainError
from waa.train.lora import check_trainable, language_linear_names, lora_config, outside_language_linear


@pytest.fixture(scope="module")
def model(tiny_model):
    from transformers import AutoModelForImageTextToText

    return AutoModelForImageTextToText.from_pretrained(tiny_model)


def test_targets_and_exclusions(model):
    """Attention and MLP projections are targeted; the vision tower, merger and lm_head are excluded."""
    assert {"q_proj", "k_proj", "v_proj", "o_proj", "gate_proj", "up_proj", "down_proj"} <= set(
        language_linear_names(model)
    )
    outside = outside_language_linear(model)
    assert "lm_head" in outside and any(".visual." in n for n in outside)
    cfg = lora_config(model, TrainConfig(dataset="d", base_model="m", out="o"))
    assert all(re.fullmatch(cfg.exclude_modules, n) for n in outside)
    assert not any(re.fullmatch(cfg.exclude_modules, n) for n, _ in model.named_modules() if "language_model" in n)
    assert (cfg.r, cfg.lora_alpha, cfg.lora_dropout) == (8, 16, 0.0)


def test_stray_trainable_weight_is_refused(model):
    """A trainable weight outside the LoRA layers is named."""
    from peft import get_peft_model

    peft_model = get_peft_model(model, lora_config(model, TrainConfig(dataset="d", base_model="m", out="o")))
    assert check_trainable(peft_model) > 0
    next(p for n, p in peft_model.named_parameters() if "visual" in n).requires_grad_(True)
    with pytest.raises(TrainError, match="visual"):
        check_trainable(peft_model)


@pytest.fixture(scope="module")
def qwen3_5(tmp_path_factory):
    """A tiny random Qwen3.5 (Gated DeltaNet and full-attention layers, Qwen3-VL vision tower)."""
    from transformers import AutoModelForImageTextToText

    from waa.train.tiny import TinyModelConfig, build_tiny_model

    folder = build_tiny_model(tmp_path_factory.mktemp("qwen3_5"), TinyModelConfig(family="qwen3_5"))
    return AutoModelForImageTextToText.from_pretrained(folder)


def test_qwen3_5_targets_exist_and_the_vision_tower_stays_frozen(qwen3_5):
    """On Qwen3.5 LoRA wraps the attention, linear-attention and MLP projections; nothing of the vision tower
    or its merger trains."""
    from peft import get_peft_model

    assert type(qwen3_5).__name__ == "Qwen3_5ForConditionalGeneration"
    names = set(language_linear_names(qwen3_5))
    expected = {"q_proj", "k_proj", "v_proj", "o_proj", "gate_proj", "up_proj", "down_proj"}
    linear_attention = {"in_proj_qkv", "in_proj_z", "in_proj_a", "in_proj_b", "out_proj"}
    assert expected | linear_attention <= names
    peft_model = get_peft_model(qwen3_5, lora_config(qwen3_5, TrainConfig(dataset="d", base_model="m", out="o")))
    wrapped = {n.rsplit(".", 1)[-1] for n, m in peft_model.named_modules() if hasattr(m, "lora_A")}
    assert wrapped == names
    assert not any(hasattr(m, "lora_A") for n, m in peft_model.named_modules() if ".visual." in f".{n}.")
    trainable = [n for n, p in peft_model.named_parameters() if p.requires_grad]
    assert trainable and not any("visual" in n for n in trainable)
    assert check_trainable(peft_model) == sum(p.numel() for p in peft_model.parameters() if p.requires_grad)


def test_qwen3_5_9b_trains_the_papers_21_6m_parameters():
    """With transformers' Qwen3.5-9B-style default config (no weights: meta tensors), rank-8 LoRA on the language
    model's linear layers is 21.6M trainable parameters, as paper table 5 reports."""
    import torch
    from peft import get_peft_model
    from transformers import Qwen3_5Config, Qwen3_5ForConditionalGeneration

    with torch.device("meta"):
        model = Qwen3_5ForConditionalGeneration(Qwen3_5Config())
        peft_model = get_peft_model(model, lora_config(model, TrainConfig(dataset="d", base_model="m", out="o")))
    assert round(check_trainable(peft_model) / 1e6, 1) == 21.6
