"""The training log (one JSON line per logged step) and the loss plot."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

LOG_FILE = "train_log.jsonl"
PLOT_FILE = "loss.png"


def training_log_callback(out: Path) -> Any:
    """A ``TrainerCallback`` appending every log event (step, epoch, loss, lr, ...) to ``out/train_log.jsonl``."""
    from transformers import TrainerCallback

    class _Log(TrainerCallback):
        def on_train_begin(self, args, state, control, **kw):
            (out / LOG_FILE).write_text("", encoding="utf-8")

        def on_log(self, args, state, control, logs=None, **kw):
            row = {"step": state.global_step, "epoch": state.epoch, **(logs or {})}
            with (out / LOG_FILE).open("a", encoding="utf-8") as f:
                f.write(json.dumps(row) + "\n")

    return _Log()


def read_log(out: Path) -> list[dict[str, Any]]:
    path = out / LOG_FILE
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines() if line.strip()]


def plot_loss(out: Path) -> Path | None:
    """``out/loss.png``: training loss per optimizer step (``None`` when no loss was logged)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [r for r in read_log(out) if "loss" in r]
    if not rows:
        return None
    fig, ax = plt.subplots(figsize=(6, 3.5), dpi=120)
    ax.plot([r["step"] for r in rows], [r["loss"] for r in rows], marker=".", lw=1)
    ax.set_xlabel("optimizer step")
    ax.set_ylabel("loss (target tool call)")
    ax.set_title(f"waa train: {out.name}")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    path = out / PLOT_FILE
    fig.savefig(path)
    plt.close(fig)
    return path
