"""The training configuration: paper table-5 defaults and validation."""

import pytest

from waa.train.config import TrainConfig
from waa.train.errors import TrainConfigError


def test_defaults_follow_table_5():
    """Rank 8, alpha 16, dropout 0, lr 5e-5 cosine with 5 % warm-up, 10 epochs, batch 1, global 4, 24,576 tokens."""
    c = TrainConfig(dataset="d", base_model="m", out="o")
    assert (c.lora_r, c.lora_alpha, c.lora_dropout) == (8, 16, 0.0)
    assert (c.learning_rate, c.scheduler, c.warmup_ratio, c.epochs) == (5e-5, "cosine", 0.05, 10.0)
    assert (c.batch_size, c.global_batch, c.max_length, c.enable_thinking) == (1, 4, 24_576, False)
    assert c.bf16 is None and c.gradient_checkpointing is None  # decided by the device: on a GPU only


@pytest.mark.parametrize(
    ("field", "value", "match"),
    [
        ("learning_rate", 0.0, "learning_rate"),
        ("scheduler", "step", "unknown scheduler"),
        ("max_steps", 0, "max_steps"),
        ("lora_r", 0, "lora_r"),
        ("warmup_ratio", 1.0, "warmup_ratio"),
    ],
)
def test_bad_values_are_refused(field, value, match):
    """Each bad value gets a message naming the setting."""
    with pytest.raises(TrainConfigError, match=match):
        TrainConfig(dataset="d", base_model="m", out="o", **{field: value})


def test_missing_inputs_are_named(tmp_path):
    """A folder that is not an export, or a base model that is not local, is refused before loading anything."""
    with pytest.raises(TrainConfigError, match="not a `waa sft export` folder"):
        TrainConfig(dataset=str(tmp_path), base_model=str(tmp_path), out="o").check_paths()
    (tmp_path / "hf").mkdir()
    with pytest.raises(TrainConfigError, match="no model hub"):
        TrainConfig(dataset=str(tmp_path), base_model="Qwen/Qwen3-VL-8B", out="o").check_paths()


def test_round_trip_and_unknown_keys():
    """to_dict / from_dict round-trip; an unknown key is named."""
    c = TrainConfig(dataset="d", base_model="m", out="o", max_steps=3)
    assert TrainConfig.from_dict(c.to_dict()) == c
    with pytest.raises(TrainConfigError, match="lora_rank"):
        TrainConfig.from_dict({**c.to_dict(), "lora_rank": 4})


@pytest.mark.parametrize(("world", "batch", "steps"), [(1, 1, 4), (2, 1, 2), (4, 1, 1), (2, 2, 1), (1, 2, 2)])
def test_global_batch_is_four_on_any_world_size(world, batch, steps, monkeypatch):
    """The accumulation is 4 / (batch x world size): every launch makes the paper's global batch of 4."""
    monkeypatch.delenv("WORLD_SIZE", raising=False)
    c = TrainConfig(dataset="d", base_model="m", out="o", batch_size=batch, world_size=world)
    assert c.accumulation(c.resolved_world_size()) == steps
    assert steps * batch * world == c.global_batch == 4


def test_world_size_that_cannot_make_the_global_batch_is_refused(monkeypatch, tmp_path):
    """3 GPUs (or 8) cannot make a global batch of 4: refused when configured, and when the launcher says so."""
    monkeypatch.delenv("WORLD_SIZE", raising=False)
    with pytest.raises(TrainConfigError, match="cannot be made from 1 example"):
        TrainConfig(dataset="d", base_model="m", out="o", world_size=3)
    with pytest.raises(TrainConfigError, match=r"batch_size x world_size \(8\) must divide"):
        TrainConfig(dataset="d", base_model="m", out="o", batch_size=2, world_size=4)
    monkeypatch.setenv("WORLD_SIZE", "3")
    launched = TrainConfig(dataset="d", base_model="m", out="o")
    with pytest.raises(TrainConfigError, match="on 3 device"):
        launched.accumulation(launched.resolved_world_size())
    with pytest.raises(TrainConfigError, match="launcher started 3 processes"):
        TrainConfig(dataset="d", base_model="m", out="o", world_size=2).resolved_world_size()


def test_sft_arguments_carry_the_derived_accumulation(monkeypatch, tmp_path):
    """The trainer's settings hold the accumulation of the world size the launcher reports (no GPU needed)."""
    from waa.train.trainer import sft_arguments

    monkeypatch.setenv("WORLD_SIZE", "2")
    args = sft_arguments(TrainConfig(dataset="d", base_model="m", out="o"), tmp_path, gpu=False, bf16=False)
    assert (args["per_device_train_batch_size"], args["gradient_accumulation_steps"]) == (1, 2)
