"""Tiny random-weight Qwen-VL models with an offline tokenizer and a real processor (smoke tests, CI).

No model hub is reachable here, so ``waa sft tiny-model`` builds everything locally: a byte-level
BPE tokenizer trained in a fraction of a second on the harness's own prompt texts (plus Qwen's
special tokens), the family's variant of waa's chat template (:mod:`waa.train.chat_template`), the
family's image and video processors, and a model of a few hundred thousand parameters from its
config. The folder loads like a hub checkpoint (``AutoProcessor`` / ``AutoModelForImageTextToText``),
so training, serving and the ``openai`` pilot run end to end without weights. Its answers are noise.

Families: ``qwen2_5_vl`` (Qwen2.5-VL), ``qwen3_vl`` (Qwen3-VL) and ``qwen3_5`` (Qwen3.5, the paper's
pilot: ``transformers``' ``Qwen3_5ForConditionalGeneration``, whose language model mixes Gated DeltaNet
linear-attention layers with full-attention ones, and the Qwen3-VL processor it ships with).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from waa.tools.main_tools import main_definitions
from waa.train.chat_template import CHAT_TEMPLATE, chat_template, variant_for
from waa.train.errors import TinyModelError

FAMILIES = ("qwen2_5_vl", "qwen3_vl", "qwen3_5")

#: Qwen's special tokens, in the order they get ids after the BPE vocabulary.
SPECIAL_TOKENS = (
    "<|endoftext|>",
    "<|im_start|>",
    "<|im_end|>",
    "<|vision_start|>",
    "<|vision_end|>",
    "<|vision_pad|>",
    "<|image_pad|>",
    "<|video_pad|>",
    "<tool_call>",
    "</tool_call>",
    "<tool_response>",
    "</tool_response>",
    "<think>",
    "</think>",
)


@dataclass
class TinyModelConfig:
    """Sizes of a tiny model.

    Attributes:
        family: ``qwen2_5_vl``, ``qwen3_vl`` or ``qwen3_5``.
        vocab_size: BPE merges target (the special tokens come on top).
        hidden_size: Width of the language model.
        layers: Decoder layers.
        heads: Attention heads (``kv_heads`` for keys/values).
        vision_hidden: Width of the vision encoder.
        vision_depth: Vision encoder blocks.
        max_pixels: Largest image area the processor keeps (bounds image tokens per Canvas).
        seed: Weight initialisation seed.
    """

    family: str = "qwen2_5_vl"
    vocab_size: int = 4096
    hidden_size: int = 64
    layers: int = 2
    heads: int = 4
    kv_heads: int = 2
    vision_hidden: int = 32
    vision_depth: int = 2
    max_pixels: int = 128 * 32 * 32
    seed: int = 0

    def __post_init__(self) -> None:
        if self.family not in FAMILIES:
            raise TinyModelError(f"unknown family {self.family!r}; choose one of {', '.join(FAMILIES)}")
        if self.hidden_size % self.heads or self.heads % self.kv_heads:
            raise TinyModelError("hidden_size must divide by heads, and heads by kv_heads")
        if min(self.vocab_size, self.layers, self.vision_depth, self.max_pixels) <= 0:
            raise TinyModelError("sizes must be positive")


def _corpus() -> list[str]:
    """Text to learn merges from: the harness's prompts, tool schemas and the shapes of calls and feedback."""
    prompts = resources.files("waa.models.prompts")
    texts = [p.read_text(encoding="utf-8") for p in prompts.iterdir() if p.name.endswith(".md")]
    texts.append(CHAT_TEMPLATE)
    texts += [json.dumps(d.openai_schema()) for d in main_definitions()]
    texts.append(
        '{"name": "detect_region", "arguments": {"query": "the red cube"}} region_1 seed_2 action_7 '
        "BUDGET: turn 1/50, physical ops 0/50 CONTROL MEMORY PENDING ACTION VALID REFERENCES LATEST FEEDBACK "
        "0123456789 [0.593, -0.015, -0.086] m TASK: put the bowl on the plate OBSERVED: INTENT:"
    )
    return texts


def build_tokenizer(vocab_size: int) -> Any:
    """A byte-level BPE tokenizer (Qwen special tokens, ChatML template), trained offline."""
    from tokenizers import Tokenizer, decoders, models, pre_tokenizers, trainers
    from transformers import PreTrainedTokenizerFast

    tok = Tokenizer(models.BPE())
    tok.pre_tokenizer = pre_tokenizers.ByteLevel(add_prefix_space=False)
    tok.decoder = decoders.ByteLevel()
    trainer = trainers.BpeTrainer(
        vocab_size=vocab_size,
        initial_alphabet=pre_tokenizers.ByteLevel.alphabet(),
        special_tokens=list(SPECIAL_TOKENS),
        show_progress=False,
    )
    tok.train_from_iterator(_corpus(), trainer)
    fast = PreTrainedTokenizerFast(
        tokenizer_object=tok,
        eos_token="<|im_end|>",
        pad_token="<|endoftext|>",
        extra_special_tokens={"image_token": "<|image_pad|>", "video_token": "<|video_pad|>"},
        model_max_length=32768,
    )
    fast.chat_template = CHAT_TEMPLATE
    return fast


def _model_config(cfg: TinyModelConfig, tokenizer: Any) -> Any:
    ids = {t: tokenizer.convert_tokens_to_ids(t) for t in SPECIAL_TOKENS}
    text = {
        "vocab_size": len(tokenizer),
        "hidden_size": cfg.hidden_size,
        "intermediate_size": cfg.hidden_size * 2,
        "num_hidden_layers": cfg.layers,
        "num_attention_heads": cfg.heads,
        "num_key_value_heads": cfg.kv_heads,
        "max_position_embeddings": 32768,
        "eos_token_id": ids["<|im_end|>"],
        "pad_token_id": ids["<|endoftext|>"],
        "bos_token_id": ids["<|endoftext|>"],
    }
    special = {
        "image_token_id": ids["<|image_pad|>"],
        "video_token_id": ids["<|video_pad|>"],
        "vision_start_token_id": ids["<|vision_start|>"],
        "vision_end_token_id": ids["<|vision_end|>"],
        "tie_word_embeddings": False,
    }
    head_dim = cfg.hidden_size // cfg.heads
    if cfg.family == "qwen2_5_vl":
        from transformers import Qwen2_5_VLConfig

        text["rope_parameters"] = {"rope_type": "default", "rope_theta": 1e6, "mrope_section": _mrope(head_dim)}
        vision = {
            "depth": cfg.vision_depth,
            "hidden_size": cfg.vision_hidden,
            "intermediate_size": cfg.vision_hidden * 2,
            "num_heads": 2,
            "out_hidden_size": cfg.hidden_size,
            "fullatt_block_indexes": [cfg.vision_depth - 1],
            "window_size": 112,
            "patch_size": 14,
        }
        return Qwen2_5_VLConfig(text_config=text, vision_config=vision, **special)
    vision = {
        "depth": cfg.vision_depth,
        "hidden_size": cfg.vision_hidden,
        "intermediate_size": cfg.vision_hidden * 2,
        "num_heads": 2,
        "out_hidden_size": cfg.hidden_size,
        "num_position_embeddings": 256,
        "patch_size": 16,
    }
    text["head_dim"] = head_dim
    if cfg.family == "qwen3_vl":
        from transformers import Qwen3VLConfig

        text["rope_parameters"] = {"rope_type": "default", "rope_theta": 5e5, "mrope_section": _mrope(head_dim)}
        return Qwen3VLConfig(text_config=text, vision_config={**vision, "deepstack_visual_indexes": [0]}, **special)
    from transformers import Qwen3_5Config

    # Qwen3.5 rotates a quarter of each head (partial_rotary_factor 0.25) with interleaved M-RoPE, and
    # alternates Gated DeltaNet (linear attention) with full-attention layers: both kinds are built here.
    # Heads twice as wide as hidden / heads keep every rotary section non-empty.
    head_dim = 2 * head_dim
    text["head_dim"] = head_dim
    rotary = int(head_dim * 0.25)
    text["rope_parameters"] = {
        "rope_type": "default",
        "rope_theta": 1e7,
        "partial_rotary_factor": 0.25,
        "mrope_section": _mrope(rotary),
        "mrope_interleaved": True,
    }
    text["layer_types"] = ["linear_attention" if i % 2 == 0 else "full_attention" for i in range(cfg.layers)]
    text.update(
        linear_conv_kernel_dim=4,
        linear_key_head_dim=head_dim,
        linear_value_head_dim=head_dim,
        linear_num_key_heads=cfg.kv_heads,
        linear_num_value_heads=cfg.heads,
    )
    return Qwen3_5Config(text_config=text, vision_config=vision, **special)


def _mrope(rotary_dim: int) -> list[int]:
    """Temporal / height / width rotary sections summing to half the rotated size (Qwen's 16:24:24 ratio)."""
    half = rotary_dim // 2
    t = max(1, half // 4)
    h = (half - t) // 2
    return [t, h, half - t - h]


def model_type(family: str) -> str:
    """The ``config.json`` model type of a family's checkpoints (it picks the chat-template variant)."""
    return family


def build_processor(cfg: TinyModelConfig, tokenizer: Any) -> Any:
    """The family's processor (image + video processor + tokenizer + template); needs torchvision."""
    try:
        import torchvision  # noqa: F401  (the Qwen image/video processors are torchvision-based)
    except ImportError as e:
        raise TinyModelError(f"the Qwen-VL processors need torchvision ({e}); install waa[train]") from e
    from transformers import Qwen2VLImageProcessor

    template = chat_template(variant_for(model_type(cfg.family)))
    tokenizer.chat_template = template
    patch = 14 if cfg.family == "qwen2_5_vl" else 16
    image = Qwen2VLImageProcessor(
        patch_size=patch, merge_size=2, size={"shortest_edge": 4 * patch * patch, "longest_edge": cfg.max_pixels}
    )
    if cfg.family == "qwen2_5_vl":
        from transformers import Qwen2_5_VLProcessor, Qwen2VLVideoProcessor

        video = Qwen2VLVideoProcessor(patch_size=patch, merge_size=2)
        return Qwen2_5_VLProcessor(
            image_processor=image, tokenizer=tokenizer, video_processor=video, chat_template=template
        )
    # Qwen3.5 checkpoints ship the Qwen3-VL processor (transformers maps model type qwen3_5 to it).
    from transformers import Qwen3VLProcessor, Qwen3VLVideoProcessor

    video = Qwen3VLVideoProcessor(patch_size=patch, merge_size=2)
    return Qwen3VLProcessor(image_processor=image, tokenizer=tokenizer, video_processor=video, chat_template=template)


def build_tiny_model(out: str | Path, config: TinyModelConfig | None = None) -> Path:
    """Write a loadable tiny model folder (weights, config, tokenizer, processor, template).

    Returns:
        The folder.
    """
    import torch
    from transformers import AutoModelForImageTextToText, ProcessorMixin

    cfg = config or TinyModelConfig()
    out = Path(out)
    tokenizer = build_tokenizer(cfg.vocab_size)
    processor = build_processor(cfg, tokenizer)
    if not isinstance(processor, ProcessorMixin):
        raise TinyModelError(f"expected a multimodal processor, got {type(processor).__name__}")
    torch.manual_seed(cfg.seed)
    model = AutoModelForImageTextToText.from_config(_model_config(cfg, tokenizer))
    model.generation_config.eos_token_id = tokenizer.convert_tokens_to_ids("<|im_end|>")
    model.generation_config.pad_token_id = tokenizer.pad_token_id
    out.mkdir(parents=True, exist_ok=True)
    model.save_pretrained(out)
    processor.save_pretrained(out)
    (out / "README.md").write_text(
        f"# Tiny random {cfg.family} (waa sft tiny-model)\n\nRandom weights and an offline BPE tokenizer, "
        "for smoke tests and CI only: its outputs are noise.\n",
        encoding="utf-8",
    )
    return out
