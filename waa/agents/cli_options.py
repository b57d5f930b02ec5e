"""Command-line flags of the model-driven pilots, and what they build (used by ``waa run``)."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from typing import Any

from waa.models.config import IMAGE_FORMATS, ModelConfig


def add_model_args(p: argparse.ArgumentParser) -> None:
    """Flags for ``--pilot openai``, ``--grounding vlm`` and the Imagination Agent."""
    g = p.add_argument_group("model endpoint (--pilot openai, --grounding vlm, --imagination-model)")
    g.add_argument("--model", help="model name (else $WAA_MODEL), e.g. gemini-2.5-flash, gpt-4.1, Qwen/Qwen2.5-VL-7B")
    g.add_argument("--base-url", help="OpenAI-compatible endpoint (else $WAA_BASE_URL; default: OpenAI)")
    g.add_argument("--api-key-env", help="variable holding the API key (default: WAA_API_KEY, GEMINI_/OPENAI_API_KEY)")
    g.add_argument("--imagination-model", help="model of the Imagination Agent (default: none, imagine_action refused)")
    g.add_argument("--grounding-model", help="model of --grounding vlm (default: --model)")
    g.add_argument("--image-format", choices=IMAGE_FORMATS, default="png", help="Canvas encoding (default png)")
    g.add_argument("--image-max-side", type=int, help="downscale the Canvas to this longer side (px)")
    g.add_argument("--timeout", type=float, default=120.0, help="per-call timeout, seconds (default 120)")
    g.add_argument("--max-retries", type=int, default=4, help="retries on 429/5xx/timeouts (default 4)")
    g.add_argument("--price-in", type=float, help="USD per million input tokens (cost accounting)")
    g.add_argument("--price-out", type=float, help="USD per million output tokens")


@dataclass
class ModelSetup:
    """What the flags build: pilot options, the grounding config, the Imagination Agent."""

    pilot_options: dict[str, Any]
    grounding_config: Any | None
    imagination: Any | None

    def close(self) -> None:
        if self.imagination is not None:
            self.imagination.close()


def model_setup(args: argparse.Namespace) -> ModelSetup:
    """Build the model-side objects ``waa run`` needs from its parsed flags."""

    def cfg(model: str | None) -> ModelConfig:
        return ModelConfig.from_env(
            model,
            args.base_url,
            args.api_key_env,
            timeout_s=args.timeout,
            max_retries=args.max_retries,
            image_format=args.image_format,
            image_max_side=args.image_max_side,
            price_input_per_mtok=args.price_in,
            price_output_per_mtok=args.price_out,
        )

    imagination = None
    if args.imagination_model:
        from waa.agents.imagination import ImaginationAgent

        imagination = ImaginationAgent(cfg(args.imagination_model))
    grounding = None
    if args.grounding == "vlm":
        from waa.perception.grounding_vlm import VLMGroundingConfig

        grounding = VLMGroundingConfig(model=cfg(args.grounding_model or args.model), profile=args.profile)
    options: dict[str, Any] = {}
    if args.pilot == "openai":
        options = {"config": cfg(args.model), "imagination": imagination}
    return ModelSetup(options, grounding, imagination)
