"""The training configuration: paper table-5 defaults and validation."""

import pytest

from waa.train.config import TrainConfig
from waa.train.errors import TrainConfigError


def test_defaults_follow_table_5():
    """Rank 8, alpha 16, dropout 0, lr 5e-5 cosine with 5 % warm-up, 10 epochs, batch 1 x 4, 24,576 tokens."""
    c = TrainConfig(dataset="d", base_model="m", out="o")
    assert (c.lora_r, c.lora_alpha, c.lora_dropout) == (8, 16, 0.0)
    assert (c.learning_rate, c.scheduler, c.warmup_ratio, c.epochs) == (5e-5, "cosine", 0.05, 10.0)
    assert (c.batch_size, c.grad_accumulation, c.max_length, c.enable_thinking) == (1, 4, 24_576, False)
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
