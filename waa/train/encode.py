"""One dataset row -> model inputs with labels on the target tool call only, and the batch collator.

The prompt is waa's chat template (:func:`install_template`) applied to the sample's messages and
tools with the generation prompt (thinking disabled); the target is the assistant's ``<tool_call>``
text plus the end-of-turn token. Every token before the target is labelled ``-100`` (paper app. F:
earlier turns masked, the loss covers only the target call).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from waa.train.errors import TrainError

IGNORE = -100


def end_of_turn(tokenizer: Any) -> str:
    """The token that closes an assistant turn (``<|im_end|>`` for Qwen, else the tokenizer's EOS)."""
    vocab = tokenizer.get_vocab()
    if "<|im_end|>" in vocab:
        return "<|im_end|>"
    if tokenizer.eos_token:
        return tokenizer.eos_token
    raise TrainError("the tokenizer has neither <|im_end|> nor an EOS token to end the target with")


def model_type_of(folder: str | Path) -> str | None:
    """``model_type`` of a local model folder's ``config.json`` (``None`` when unreadable): it picks the
    chat-template variant."""
    try:
        doc = json.loads((Path(folder) / "config.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    kind = doc.get("model_type") if isinstance(doc, dict) else None
    return kind if isinstance(kind, str) else None


def install_template(processor: Any, model_type: str | None) -> str:
    """Put waa's chat template (the variant of ``model_type``) on ``processor``; returns the variant's name.

    Always waa's, never the checkpoint's own: the exported ShareGPT text (what LLaMA-Factory trains
    on), ``waa train``'s prompts and the served prompts are then one text (:mod:`waa.train.chat_template`).
    A checkpoint's own template would render another tools block (Qwen2/2.5-VL's drop tools altogether).
    The template is saved with the adapter, so the server can be given the same one (vLLM ``--chat-template``).
    """
    from waa.train.chat_template import chat_template, variant_for

    variant = variant_for(model_type)
    template = chat_template(variant)
    processor.chat_template = template
    if getattr(processor, "tokenizer", None) is not None:
        processor.tokenizer.chat_template = template
    return variant


def prompt_text(processor: Any, row: dict[str, Any], enable_thinking: bool = False) -> str:
    """The rendered prompt of a row (system + user with image placeholders + generation prompt)."""
    messages = json.loads(row["messages"])
    tools = json.loads(row["tools"]) if row.get("tools") else None
    # Only a template with a thinking switch is given one: transformers hands keywords a template does not
    # use to the processor instead (with a warning per call).
    switch = {"enable_thinking": enable_thinking} if "enable_thinking" in str(processor.chat_template) else {}
    return processor.apply_chat_template(
        messages, tools=tools or None, add_generation_prompt=True, tokenize=False, **switch
    )


def _rgb(images: list[Any] | None, where: str = "example") -> list[Any] | None:
    """Images as RGB; bytes (a dataset row's, see :mod:`waa.train.dataset`) through the restricted decoder."""
    from waa.traces.recorded import decode_image

    if not images:
        return None
    return [(decode_image(im, where) if isinstance(im, bytes) else im).convert("RGB") for im in images]


def encode_row(processor: Any, row: dict[str, Any], enable_thinking: bool = False) -> dict[str, Any]:
    """Tensors of one row: ``input_ids``, ``attention_mask``, ``labels`` and the image tensors.

    Raises:
        TrainError: If the target's tokens cannot be located at the end of the sequence.
    """
    tokenizer = processor.tokenizer
    prompt = prompt_text(processor, row, enable_thinking)
    target = row["target"] + end_of_turn(tokenizer)
    images = _rgb(row.get("images"), f"example {row.get('id')}")
    enc = processor(text=[prompt + target], images=images, return_tensors="pt")
    ids = enc["input_ids"][0]
    tail = tokenizer(target, add_special_tokens=False)["input_ids"]
    if ids[-len(tail) :].tolist() == tail:
        start = len(ids) - len(tail)
    else:  # the target merged with the prompt's last token: measure the prompt alone
        prompt_ids = processor(text=[prompt], images=images, return_tensors="pt")["input_ids"][0]
        start = len(prompt_ids)
        if ids[:start].tolist() != prompt_ids.tolist():
            raise TrainError(f"example {row.get('id')}: the prompt's tokens change when the target follows")
    labels = ids.clone()
    labels[:start] = IGNORE
    out = {k: v[0] if k in ("input_ids", "attention_mask", "mm_token_type_ids") else v for k, v in enc.items()}
    out["labels"] = labels
    return out


class ToolCallCollator:
    """Encodes rows on the fly (images stay compressed in the dataset) and pads a batch.

    Args:
        processor: The base model's processor.
        enable_thinking: Passed to the chat template.
    """

    def __init__(self, processor: Any, enable_thinking: bool = False) -> None:
        self.processor = processor
        self.enable_thinking = enable_thinking
        tok = processor.tokenizer
        self.pad_id = tok.pad_token_id if tok.pad_token_id is not None else tok.convert_tokens_to_ids(end_of_turn(tok))

    def __call__(self, rows: list[dict[str, Any]]) -> dict[str, Any]:
        import torch

        encoded = [encode_row(self.processor, r, self.enable_thinking) for r in rows]
        width = max(len(e["input_ids"]) for e in encoded)
        pads = {"input_ids": self.pad_id, "attention_mask": 0, "labels": IGNORE, "mm_token_type_ids": 0}
        batch: dict[str, Any] = {}
        for key, value in pads.items():
            if key in encoded[0]:
                batch[key] = torch.stack(
                    [torch.nn.functional.pad(e[key], (0, width - len(e[key])), value=value) for e in encoded]
                )
        for key in ("pixel_values", "image_grid_thw"):
            if key in encoded[0]:
                batch[key] = torch.cat([e[key] for e in encoded])
        return batch
