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
