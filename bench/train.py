"""Pilot-distillation benchmark: dataset size, tokens per example and LoRA SFT throughput on this machine.

Without ``--dataset``, one scripted robosuite/lift episode is run and exported; without
``--base-model``, a tiny random Qwen2.5-VL is built (``waa sft tiny-model``). Then ``--steps``
optimizer steps of ``waa train`` (table-5 settings: batch 1 x accumulation 4) run on the CPU
(or the GPU when there is one) and the figures are printed: examples per split, tokens per
example (image tokens included), examples/s and tokens/s.

Run: ``OMP_NUM_THREADS=1 .venv/bin/python bench/train.py [--dataset D] [--base-model M] [--steps 10] [--smoke]``
(``--smoke``: one optimizer step: a check that it runs; the episode, export and tiny model are made as usual).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("HF_HUB_OFFLINE", "1")

from waa.train.config import TrainConfig  # noqa: E402
from waa.train.export import ExportConfig, export  # noqa: E402
from waa.train.tiny import TinyModelConfig, build_tiny_model  # noqa: E402
from waa.train.trainer import train  # noqa: E402


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default="runs/bench_train", help="work folder")
    p.add_argument("--dataset", help="an existing `waa sft export` folder")
    p.add_argument("--base-model", help="a local model folder (default: a tiny random Qwen2.5-VL)")
    p.add_argument("--family", default="qwen2_5_vl", help="tiny model family when --base-model is omitted")
    p.add_argument("--steps", type=int, default=10, help="optimizer steps (x4 examples each)")
    p.add_argument("--smoke", action="store_true", help="one optimizer step (overrides --steps)")
    args = p.parse_args()
    if args.smoke:
        args.steps = 1
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    model = Path(args.base_model) if args.base_model else build_tiny_model(out / "tiny", TinyModelConfig(args.family))
    dataset = Path(args.dataset) if args.dataset else None
    if dataset is None:
        run = out / "lift"
        if not (run / "episode.json").is_file():
            cmd = [sys.executable, "-m", "waa.cli", "run", "robosuite/lift", "--out", str(run)]
            subprocess.run(cmd, check=True, capture_output=True)
        dataset = out / "dataset"
        export(ExportConfig(runs=[str(run)], out=str(dataset), processor=str(model), overwrite=True))
    card = json.loads((dataset / "card.json").read_text())
    for split, s in card["splits"].items():
        tok = s["tokens"]
        tok_txt = f"tokens/example min {tok['min']} mean {tok['mean']} max {tok['max']}" if tok else "tokens n/a"
        print(f"dataset {split}: {s['examples']} examples from {s['episodes']} episodes; {tok_txt}")
    s = train(TrainConfig(dataset=str(dataset), base_model=str(model), out=str(out / "adapter"), max_steps=args.steps))
    print(
        f"train on {s.device}: {s.steps} steps x 4 examples in {s.train_s:.1f} s -> {s.examples_per_s:.3f} examples/s, "
        f"{s.tokens_per_s:.0f} tokens/s (mean {s.mean_tokens:.0f} tokens/example, {s.trainable_params} LoRA params); "
        f"loss {s.first_loss:.3f} -> {s.last_loss:.3f}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
