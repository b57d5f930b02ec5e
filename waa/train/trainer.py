"""``waa train``: LoRA SFT of a Qwen-VL base model on a ``waa sft export`` dataset (TRL + peft).

Writes into ``out``: the adapter (``adapter_model.safetensors``, ``adapter_config.json``), the
base model's processor with waa's chat template (``chat_template.jinja``: the prompt text the model
was trained on, to serve it with), ``train_config.json``, ``train_log.jsonl``, ``loss.png`` and
``train_summary.json`` (steps, losses, examples/s, tokens/s); ``merged/`` with ``merge``.
Examples longer than ``max_length`` are skipped and counted, never truncated.

The global batch is the paper's 4 whatever the number of devices: the gradient accumulation is
``global_batch / (batch_size x world_size)`` (:meth:`TrainConfig.accumulation`), and a launch whose
world size does not divide it is refused before anything is loaded.

The dataset is read through the resolver (:mod:`waa.train.dataset`) and fully checked before the
model is loaded or anything is written into ``out``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from waa.train.config import TrainConfig
from waa.train.encode import ToolCallCollator, encode_row, install_template, model_type_of
from waa.train.errors import TrainConfigError, TrainError
from waa.train.lora import check_trainable, lora_config
from waa.train.progress import plot_loss, read_log, training_log_callback


@dataclass
class TrainSummary:
    """What a training run did (also ``train_summary.json``)."""

    out: str
    examples: int
    skipped_too_long: int
    steps: int
    first_loss: float | None
    last_loss: float | None
    trainable_params: int
    train_s: float
    examples_per_s: float
    tokens_per_s: float
    mean_tokens: float
    device: str
    template: str
    world_size: int = 1
    grad_accumulation: int = 1
    global_batch: int = 1


class _CountingCollator(ToolCallCollator):
    """Counts examples and tokens as they are fed (throughput figures)."""

    examples = 0
    tokens = 0

    def __call__(self, rows):
        batch = super().__call__(rows)
        self.examples += len(rows)
        self.tokens += int(batch["attention_mask"].sum())
        return batch


def load_split(config: TrainConfig) -> Any:
    """The configured split, read as data (:func:`waa.train.dataset.load_split`)."""
    from waa.train import dataset

    return dataset.load_split(config.dataset, config.split)


def token_lengths(processor: Any, rows: Any, enable_thinking: bool = False) -> list[int]:
    """Tokens of every row, image tokens included (every row is encoded once here, before training).

    Raises:
        TrainError: ``example ID: reason`` for a row the chat template or processor cannot encode (a
            dataset from elsewhere may hold tools or text the template was not written for).
    """
    lengths = []
    for r in rows:
        try:
            lengths.append(len(encode_row(processor, r, enable_thinking)["input_ids"]))
        except TrainError:
            raise
        except Exception as e:  # the template / processor is third-party code fed with data: name the row
            raise TrainError(f"example {r.get('id')}: cannot be encoded: {type(e).__name__}: {e}") from None
    return lengths


def sft_arguments(config: TrainConfig, out: Path, gpu: bool, bf16: bool) -> dict[str, Any]:
    """The ``trl.SFTConfig`` settings of a run (table 5; the accumulation from the global batch and world size).

    Raises:
        TrainConfigError: If the world size cannot make the global batch (see :meth:`TrainConfig.accumulation`).
    """
    world = config.resolved_world_size()
    return {
        "output_dir": str(out / "checkpoints"),
        "num_train_epochs": config.epochs,
        "max_steps": config.max_steps,
        "learning_rate": config.learning_rate,
        "lr_scheduler_type": config.scheduler,
        "warmup_steps": config.warmup_ratio,  # a float in [0, 1) is a share of the steps
        "per_device_train_batch_size": config.batch_size,
        "gradient_accumulation_steps": config.accumulation(world),
        "bf16": bf16,
        "activation_checkpointing": config.gradient_checkpointing if config.gradient_checkpointing is not None else gpu,
        "logging_steps": config.logging_steps,
        "save_strategy": "no",
        "report_to": "none",
        "seed": config.seed,
        "remove_unused_columns": False,
        "dataset_kwargs": {"skip_prepare_dataset": True},
        "max_length": None,
        "use_cpu": not gpu,
        "dataloader_num_workers": 0,
    }


def train(config: TrainConfig) -> TrainSummary:
    """Run LoRA SFT as configured (see the module docstring for what is written)."""
    config.check_paths()
    world = config.resolved_world_size()
    accumulation = config.accumulation(world)  # a world size that cannot make the global batch stops here
    rows = load_split(config)  # a refused dataset stops here: no model loaded, nothing written
    import torch
    from transformers import AutoModelForImageTextToText, AutoProcessor
    from trl import SFTConfig, SFTTrainer

    gpu = torch.cuda.is_available()
    # bandit B615 kept (here and below): base_model is a local folder (check_paths), read with
    # local_files_only=True: nothing is downloaded
    processor = AutoProcessor.from_pretrained(config.base_model, local_files_only=True)  # nosec B615
    template = install_template(processor, model_type_of(config.base_model))
    lengths = token_lengths(processor, rows, config.enable_thinking)
    keep = [i for i, n in enumerate(lengths) if n <= config.max_length]
    if not keep:
        raise TrainConfigError(f"every example is longer than max_length={config.max_length} tokens")
    rows = rows.select(keep)
    out = Path(config.out)
    out.mkdir(parents=True, exist_ok=True)
    config.save(out / "train_config.json")
    dtype = torch.bfloat16 if (config.bf16 if config.bf16 is not None else gpu) else torch.float32
    # Weights as safetensors only: a pickled checkpoint (pytorch_model.bin) is refused, not unpickled.
    model = AutoModelForImageTextToText.from_pretrained(  # nosec B615
        config.base_model, dtype=dtype, use_safetensors=True, local_files_only=True
    )
    peft_config = lora_config(model, config)
    args = SFTConfig(**sft_arguments(config, out, gpu, dtype == torch.bfloat16))
    collator = _CountingCollator(processor, config.enable_thinking)
    trainer = SFTTrainer(
        model=model,
        args=args,
        data_collator=collator,
        train_dataset=rows,
        processing_class=processor,
        peft_config=peft_config,
        callbacks=[training_log_callback(out)],
    )
    trainable = check_trainable(trainer.model)
    metrics = trainer.train().metrics
    trainer.model.save_pretrained(out)
    processor.save_pretrained(out)
    if config.merge:
        merged = trainer.model.merge_and_unload()
        merged.save_pretrained(out / "merged")
        processor.save_pretrained(out / "merged")
    if (out / "checkpoints").is_dir() and not any((out / "checkpoints").iterdir()):
        (out / "checkpoints").rmdir()
    plot_loss(out)
    losses = [r["loss"] for r in read_log(out) if "loss" in r]
    train_s = float(metrics.get("train_runtime", 0.0)) or 1e-9
    summary = TrainSummary(
        out=str(out),
        examples=len(rows),
        skipped_too_long=len(lengths) - len(keep),
        steps=trainer.state.global_step,
        first_loss=losses[0] if losses else None,
        last_loss=losses[-1] if losses else None,
        trainable_params=trainable,
        train_s=round(train_s, 3),
        examples_per_s=round(collator.examples / train_s, 4),
        tokens_per_s=round(collator.tokens / train_s, 1),
        mean_tokens=round(sum(lengths[i] for i in keep) / len(keep), 1),
        device=torch.cuda.get_device_name() if gpu else "cpu",
        template=template,
        world_size=world,
        grad_accumulation=accumulation,
        global_batch=config.global_batch,
    )
    (out / "train_summary.json").write_text(json.dumps(summary.__dict__, indent=2) + "\n", encoding="utf-8")
    return summary
