"""The LoRA SFT configuration; the defaults are the paper's table 5 (appendix F)."""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any

from waa.train.errors import TrainConfigError

SCHEDULERS = ("cosine", "linear", "constant", "constant_with_warmup")


@dataclass
class TrainConfig:
    """What ``waa train`` does.

    Attributes:
        dataset: A ``waa sft export`` folder (its ``hf/`` copy is read).
        base_model: A local model folder (weights, config, processor), e.g. from ``waa sft tiny-model``.
        out: Where the adapter, the training log and the loss plot go.
        split: Dataset split to train on (the in-domain ``train`` split).
        epochs: Passes over the split (table 5: 10).
        max_steps: Optimizer steps to stop after (``-1``: the epochs decide), for smoke runs.
        learning_rate: Peak learning rate (table 5: 5e-5).
        scheduler: Learning-rate schedule (table 5: cosine).
        warmup_ratio: Share of the steps spent warming up (table 5: 5 %).
        batch_size: Examples per device per step (table 5: 1).
        global_batch: Examples per optimizer step over every device (table 5: 4, on 4 GPUs); the gradient
            accumulation is derived from it (:meth:`accumulation`), so a run on 1, 2 or 4 GPUs trains alike.
        world_size: Devices (processes) the run spans; ``None`` reads ``WORLD_SIZE`` as ``torchrun`` /
            ``accelerate launch`` set it (1 without them). Give it to check a launch plan without GPUs.
        max_length: Longest example in tokens, image tokens included; longer ones are skipped, never cut
            (a cut would remove the target call).
        lora_r: LoRA rank (table 5: 8).
        lora_alpha: LoRA scale (table 5: 16).
        lora_dropout: LoRA dropout (table 5: 0).
        bf16: bf16 mixed precision; ``None`` = on a GPU only.
        gradient_checkpointing: ``None`` = on a GPU only.
        enable_thinking: Passed to the chat template (table 5: thinking disabled).
        merge: Also write ``merged/``, the base model with the adapter folded in (a plain model folder to serve).
        seed: Seed of the LoRA initialisation and the data order.
        logging_steps: Optimizer steps between training-log lines.
    """

    dataset: str
    base_model: str
    out: str
    split: str = "train"
    epochs: float = 10.0
    max_steps: int = -1
    learning_rate: float = 5e-5
    scheduler: str = "cosine"
    warmup_ratio: float = 0.05
    batch_size: int = 1
    global_batch: int = 4
    world_size: int | None = None
    max_length: int = 24_576
    lora_r: int = 8
    lora_alpha: int = 16
    lora_dropout: float = 0.0
    bf16: bool | None = None
    gradient_checkpointing: bool | None = None
    enable_thinking: bool = False
    merge: bool = False
    seed: int = 0
    logging_steps: int = 1

    def __post_init__(self) -> None:
        if self.epochs <= 0 and self.max_steps <= 0:
            raise TrainConfigError("give epochs > 0 or max_steps > 0")
        if self.max_steps == 0 or self.max_steps < -1:
            raise TrainConfigError(f"max_steps must be positive or -1 (the epochs decide), got {self.max_steps}")
        if not 0 < self.learning_rate < 1:
            raise TrainConfigError(f"learning_rate must be in (0, 1), got {self.learning_rate}")
        if self.scheduler not in SCHEDULERS:
            raise TrainConfigError(f"unknown scheduler {self.scheduler!r}; choose one of {', '.join(SCHEDULERS)}")
        if not 0 <= self.warmup_ratio < 1:
            raise TrainConfigError(f"warmup_ratio must be in [0, 1), got {self.warmup_ratio}")
        for name in ("batch_size", "global_batch", "max_length", "lora_r", "lora_alpha", "logging_steps"):
            if getattr(self, name) < 1:
                raise TrainConfigError(f"{name} must be at least 1, got {getattr(self, name)}")
        if self.world_size is not None:
            if self.world_size < 1:
                raise TrainConfigError(f"world_size must be at least 1, got {self.world_size}")
            self.accumulation(self.world_size)  # refuse a plan that cannot reach the global batch now
        if not 0 <= self.lora_dropout < 1:
            raise TrainConfigError(f"lora_dropout must be in [0, 1), got {self.lora_dropout}")

    def resolved_world_size(self) -> int:
        """The devices of this run: ``world_size``, else ``WORLD_SIZE`` from the launcher, else 1.

        Raises:
            TrainConfigError: If ``world_size`` was given and the launcher started another number of processes.
        """
        env = os.environ.get("WORLD_SIZE")
        launched = int(env) if env and env.isdigit() and int(env) > 0 else None
        if self.world_size is not None and launched is not None and launched != self.world_size:
            raise TrainConfigError(
                f"world_size is {self.world_size} but the launcher started {launched} processes (WORLD_SIZE)"
            )
        return self.world_size or launched or 1

    def accumulation(self, world_size: int) -> int:
        """Gradient accumulation steps that make ``global_batch`` on ``world_size`` devices.

        ``global_batch / (batch_size * world_size)``; refused when that is not a whole number of steps
        (the global batch would silently differ from the paper's).

        Raises:
            TrainConfigError: If ``batch_size * world_size`` does not divide ``global_batch``.
        """
        per_step = self.batch_size * world_size
        if self.global_batch % per_step:
            raise TrainConfigError(
                f"a global batch of {self.global_batch} cannot be made from {self.batch_size} example(s) per device "
                f"on {world_size} device(s): batch_size x world_size ({per_step}) must divide the global batch"
            )
        return self.global_batch // per_step

    def check_paths(self) -> None:
        """Refuse missing inputs before anything heavy is imported.

        Raises:
            TrainConfigError: If the dataset has no ``hf/`` folder or the base model no ``config.json``.
            RecordedDataError: If the dataset's ``hf/`` is a link leading out of it.
        """
        from waa.traces.recorded import RecordedFolder

        hf = Path(self.dataset) / "hf"
        if not Path(self.dataset).is_dir() or not (hf.is_dir() or hf.is_symlink()):
            raise TrainConfigError(f"{self.dataset} is not a `waa sft export` folder (no hf/ inside)")
        RecordedFolder(self.dataset).subfolder("hf")  # a link out of the dataset is refused here
        if not (Path(self.base_model) / "config.json").is_file():
            raise TrainConfigError(
                f"{self.base_model} is not a local model folder (no config.json); no model hub is used here: "
                "point --base-model at a downloaded checkpoint or a `waa sft tiny-model` folder"
            )

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    def save(self, path: Path) -> None:
        path.write_text(json.dumps(self.to_dict(), indent=2) + "\n", encoding="utf-8")

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> TrainConfig:
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - known)
        if unknown:
            raise TrainConfigError(f"unknown training settings: {', '.join(unknown)}")
        return cls(**d)
