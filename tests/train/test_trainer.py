"""`waa train` on the tiny model: ~30 CPU steps, loss decreases, the adapter reloads and generates."""

import json

import pytest

from waa.train.config import TrainConfig
from waa.train.progress import read_log
from waa.train.trainer import train

STEPS = 30


@pytest.fixture(scope="module")
def trained(dataset, tiny_model, tmp_path_factory):
    out = tmp_path_factory.mktemp("adapter") / "a"
    config = TrainConfig(
        dataset=str(dataset),
        base_model=str(tiny_model),
        out=str(out),
        max_steps=STEPS,
        global_batch=1,
        learning_rate=2e-3,
        merge=True,
    )
    return train(config), out


def test_loss_decreases(trained):
    """The mean logged loss over the last five steps is below that of the first five."""
    summary, out = trained
    losses = [r["loss"] for r in read_log(out) if "loss" in r]
    assert summary.steps == STEPS == len(losses)
    assert sum(losses[-5:]) / 5 < sum(losses[:5]) / 5
    assert (out / "loss.png").stat().st_size > 0
    assert json.loads((out / "train_summary.json").read_text())["tokens_per_s"] > 0


def test_only_language_model_lora_trains(trained, tiny_model):
    """The adapter holds LoRA weights of the language model only (vision tower and projector frozen)."""
    from safetensors.torch import load_file

    _, out = trained
    names = list(load_file(out / "adapter_model.safetensors"))
    assert names and all("lora_" in n and "language_model" in n for n in names)
    assert not any("visual" in n for n in names)


def test_adapter_carries_the_training_template_and_batch(trained):
    """The adapter folder holds waa's chat template (what it was trained on, to serve with) and the run's
    global batch = batch x world size x accumulation."""
    from waa.train.chat_template import chat_template

    summary, out = trained
    assert (out / "chat_template.jinja").read_text() == chat_template("chatml") == chat_template(summary.template)
    assert (out / "merged" / "chat_template.jinja").read_text() == chat_template("chatml")
    assert (summary.global_batch, summary.world_size, summary.grad_accumulation) == (1, 1, 1)


def test_adapter_reloads_and_generates(trained, tiny_model, dataset):
    """PeftModel loads the adapter onto the base model and generates for a real example prompt."""
    from datasets import load_from_disk
    from peft import PeftModel
    from transformers import AutoModelForImageTextToText, AutoProcessor

    from waa.train.encode import prompt_text

    _, out = trained
    processor = AutoProcessor.from_pretrained(out)
    model = PeftModel.from_pretrained(AutoModelForImageTextToText.from_pretrained(tiny_model), out)
    row = load_from_disk(str(dataset / "hf"))["train"][0]
    enc = processor(text=[prompt_text(processor, row)], images=[row["images"][0].convert("RGB")], return_tensors="pt")
    gen = model.generate(**enc, max_new_tokens=6, do_sample=False)
    assert gen.shape[1] > enc["input_ids"].shape[1]
    assert (out / "merged" / "config.json").is_file()
