"""LoRA on every linear layer of the language model; the vision encoder and projector stay frozen."""

from __future__ import annotations

from typing import Any

from waa.train.config import TrainConfig
from waa.train.errors import TrainError

#: Attribute names under which Qwen-VL (and most VLMs in transformers) keep the language model.
_LANGUAGE = ("language_model",)


def language_linear_names(model: Any) -> list[str]:
    """Leaf names of the ``nn.Linear`` layers inside the language model (``q_proj``, ``down_proj`` ...)."""
    import torch

    names = set()
    for full, module in model.named_modules():
        if isinstance(module, torch.nn.Linear) and any(f".{p}." in f".{full}." for p in _LANGUAGE):
            names.add(full.rsplit(".", 1)[-1])
    if not names:
        raise TrainError(f"{type(model).__name__} has no linear layers under a 'language_model' module")
    return sorted(names)


def outside_language_linear(model: Any) -> list[str]:
    """Full names of linear layers outside the language model (vision tower, projector, lm_head)."""
    import torch

    return [
        full
        for full, module in model.named_modules()
        if isinstance(module, torch.nn.Linear) and not any(f".{p}." in f".{full}." for p in _LANGUAGE)
    ]


def _exclude_pattern(names: list[str]) -> str | None:
    """One regex for the modules outside the language model, by their top-level prefixes (short for big models)."""
    import re

    prefixes = sorted({".".join(n.split(".")[:2]) if n.count(".") >= 2 else n for n in names})
    if not prefixes:
        return None
    return "^(" + "|".join(re.escape(p) + r"(\..*)?" for p in prefixes) + ")$"


def lora_config(model: Any, config: TrainConfig) -> Any:
    """The peft ``LoraConfig``: table-5 rank/alpha/dropout on the language model's linear layers only."""
    from peft import LoraConfig

    return LoraConfig(
        r=config.lora_r,
        lora_alpha=config.lora_alpha,
        lora_dropout=config.lora_dropout,
        target_modules=language_linear_names(model),
        exclude_modules=_exclude_pattern(outside_language_linear(model)),
        bias="none",
        task_type="CAUSAL_LM",
    )


def check_trainable(model: Any) -> int:
    """Trainable parameter count; refuses any trainable weight outside the language model's LoRA layers."""
    stray = [n for n, p in model.named_parameters() if p.requires_grad and "lora_" not in n]
    stray += [
        n for n, p in model.named_parameters() if p.requires_grad and not any(f".{x}." in f".{n}." for x in _LANGUAGE)
    ]
    if stray:
        raise TrainError(f"only LoRA layers of the language model may train; also trainable: {', '.join(stray[:5])}")
    return sum(p.numel() for p in model.parameters() if p.requires_grad)
