"""The episode config document: round trips, validation with field paths, role fallbacks."""

import json

import pytest

from waa.config_codec import ConfigError, dump_file, load_file
from waa.episode.config import OFF, EpisodeConfig, ModelsConfig, PilotConfig
from waa.harness import HarnessConfig
from waa.workspace.control import ControlConfig


def test_json_and_yaml_round_trip(tmp_path):
    """A non-default document survives JSON and YAML files unchanged."""
    cfg = EpisodeConfig(
        task="robosuite/stack",
        init=3,
        pilot=PilotConfig("openai", {"temperature_hint": 0.2}),
        harness=HarnessConfig(profile="norm_yx_1000", control=ControlConfig(max_turns=12)),
        models=ModelsConfig(model="m1", imagination_model=OFF),
    )
    for name in ("c.json", "c.yaml"):
        assert EpisodeConfig.from_dict(load_file(dump_file(cfg, tmp_path / name))) == cfg
    assert json.loads(json.dumps(cfg.to_dict())) == cfg.to_dict()


@pytest.mark.parametrize(
    ("data", "match"),
    [
        ({"harness": {"control": {"max_turns": -3}}}, r"harness\.control: max_turns must be >= 1, got -3"),
        ({"harness": {"profile": "bogus"}}, "unknown coordinate profile 'bogus'"),
        ({"harness": {"source": "lidar"}}, "unknown point-cloud source 'lidar'; sources are"),
        ({"harness": {"grounding": "oracle"}}, "unknown grounding backend 'oracle'"),
        ({"pilot": {"type": "robot"}}, "unknown pilot 'robot'; pilots are"),
        ({"harnes": {}}, "unknown field.* harnes"),
        ({"init": "three"}, "init: expected an integer"),
        ({"init": -1}, "init: must be >= 0"),
        ({"pilot": {"type": "openai", "options": {"api_key": "sk"}}}, "api_key look like secrets"),
    ],
)
def test_invalid_values_name_their_field(data, match):
    """Every invalid value is a ConfigError naming what is wrong."""
    with pytest.raises(ConfigError, match=match):
        EpisodeConfig.from_dict(data)


def test_roles_fall_back_to_the_main_model_and_none_turns_them_off():
    """Imagination, grounding and skills use the main model unless named; 'none' disables a role."""
    m = ModelsConfig(model="main-m", grounding_model="g-m", imagination_model=OFF)
    assert m.name_for("main") == "main-m" and m.name_for("skill") == "main-m"
    assert m.name_for("grounding") == "g-m" and m.for_role("imagination") is None
    assert m.for_role("skill").model == "main-m"


def test_check_runnable_names_the_missing_setting():
    """A model pilot without a model, or no task, is refused with the flag to set."""
    with pytest.raises(ConfigError, match="--model NAME or set WAA_MODEL"):
        EpisodeConfig(task="robosuite/lift", pilot=PilotConfig("openai")).check_runnable()
    with pytest.raises(ConfigError, match="no task"):
        EpisodeConfig().check_runnable()
