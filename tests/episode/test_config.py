"""The episode config document: round trips, validation with field paths, role fallbacks."""

import json

import pytest

from waa.config_codec import ConfigError, dump_file, load_file
from waa.episode.config import (
    OFF,
    ROLES,
    EpisodeConfig,
    GroundingEndpoint,
    ImaginationEndpoint,
    MainEndpoint,
    ModelsConfig,
    PilotConfig,
    SkillEndpoint,
)
from waa.harness import HarnessConfig
from waa.models.config import ModelConfig
from waa.workspace.control import ControlConfig


def test_json_and_yaml_round_trip(tmp_path):
    """A non-default document survives JSON and YAML files unchanged."""
    cfg = EpisodeConfig(
        task="robosuite/stack",
        init=3,
        pilot=PilotConfig("openai", {"temperature_hint": 0.2}),
        harness=HarnessConfig(profile="norm_yx_1000", control=ControlConfig(max_turns=12)),
        models=ModelsConfig(
            main=MainEndpoint(model="m1", base_url="http://student/v1", temperature=0.0),
            imagination=ImaginationEndpoint(model=OFF),
            skill=SkillEndpoint(model="t", base_url="http://teacher/v1", api_key_env="TEACHER_KEY"),
        ),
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
        ({"models": {"skill": {"timeout_s": 0}}}, r"models\.skill: timeout_s must be positive, got 0"),
        ({"models": {"main": {"api_key": "sk"}}}, r"models\.main: unknown field\(s\) api_key"),
        ({"models": {"teacher": {}}}, r"models: unknown field\(s\) teacher; fields are: main, imagination"),
        ({"models": {"endpoint": "http://x"}}, r"models\.endpoint \(now models\.main\): expected a mapping"),
        ({"skills": {"mode": "branch"}}, "skills.mode must be one of agent, inline, got 'branch'"),
    ],
)
def test_invalid_values_name_their_field(data, match):
    """Every invalid value is a ConfigError naming what is wrong."""
    with pytest.raises(ConfigError, match=match):
        EpisodeConfig.from_dict(data)


def test_roles_fall_back_to_the_main_endpoint_and_none_turns_them_off():
    """A role uses main's model, URL, key variable and settings unless it names its own; 'none' disables it."""
    main = MainEndpoint(model="main-m", base_url="http://student/v1", api_key_env="STUDENT_KEY", timeout_s=30)
    m = ModelsConfig(main=main, grounding=GroundingEndpoint(model="g-m"), imagination=ImaginationEndpoint(model=OFF))
    assert m.name_for("main") == "main-m" and m.name_for("skill") == "main-m"
    assert m.name_for("grounding") == "g-m" and m.for_role("imagination") is None
    skill = m.for_role("skill")
    assert type(skill) is ModelConfig
    assert (skill.model, skill.base_url, skill.api_key_env, skill.timeout_s) == (
        "main-m",
        "http://student/v1",
        "STUDENT_KEY",
        30,
    )
    assert (skill.max_retries, skill.max_tokens, skill.image_format) == (4, 4096, "png")  # the defaults
    assert all(m.for_role(r).model == "main-m" for r in ROLES if r not in ("imagination", "grounding"))
    with pytest.raises(ConfigError, match="no model role 'teacher'; roles are: main, imagination"):
        m.for_role("teacher")


def test_a_role_with_its_own_endpoint_keeps_its_own_key_and_prices():
    """The student setting: only main is the student; a teacher role never borrows the student's key
    variable or prices, but does take main's other settings."""
    main = {"model": "s", "base_url": "http://student/v1", "api_key_env": "S_KEY", "price_in": 0.1, "price_out": 0.2}
    teacher = {"model": "t", "base_url": "http://teacher/v1"}
    doc = {"main": {**main, "max_retries": 1}, "imagination": teacher, "skill": {"model": "t2"}}
    m = EpisodeConfig.from_dict({"models": doc}).models
    im, sk = m.for_role("imagination"), m.for_role("skill")
    assert (im.base_url, im.api_key_env, im.price_in, im.max_retries) == ("http://teacher/v1", None, None, 1)
    # another model at main's endpoint: main's key variable, but not its prices
    assert (sk.model, sk.base_url, sk.api_key_env, sk.price_in) == ("t2", "http://student/v1", "S_KEY", None)
    assert m.for_role("grounding").price_in == 0.1  # main's very model: main's prices


def test_role_flags_are_generated_per_role(monkeypatch, capsys):
    """--<role>-model / --<role>-base-url / --<role>-api-key-env land in models.<role>; the shared flags in
    models.main; the evolution roles have no `waa run` flags."""
    import argparse

    from waa.config_flags import add_flags, flag_overrides

    p = argparse.ArgumentParser()
    add_flags(p, EpisodeConfig)
    argv = ["--base-url", "http://student/v1", "--model", "s", "--timeout", "9", "--max-tokens", "0"]
    argv += ["--imagination-base-url", "http://teacher/v1", "--imagination-model", "t", "--skill-mode", "inline"]
    argv += ["--skill-base-url", "http://teacher/v1", "--skill-api-key-env", "T_KEY", "--grounding-model", "g"]
    got = flag_overrides(p.parse_args(argv))
    assert got == {
        "models.main.base_url": "http://student/v1",
        "models.main.model": "s",
        "models.main.timeout_s": 9.0,
        "models.main.max_tokens": 0,
        "models.imagination.base_url": "http://teacher/v1",
        "models.imagination.model": "t",
        "skills.mode": "inline",
        "models.skill.base_url": "http://teacher/v1",
        "models.skill.api_key_env": "T_KEY",
        "models.grounding.model": "g",
    }
    for role in ("learner", "editor", "reviewer"):
        with pytest.raises(SystemExit, match="^2$"):  # argparse's usage error
            p.parse_args([f"--{role}-base-url", "http://x/v1"])
        assert f"unrecognized arguments: --{role}-base-url" in capsys.readouterr().err


def test_documents_of_the_previous_version_still_load():
    """models.model / *_model / endpoint become models.main / <role>.model / main settings; a new-shape entry
    given over an old file (a flag) wins; an old explicit max_tokens null still means no limit."""
    old = {
        "model": "m",
        "imagination_model": "none",
        "grounding_model": None,
        "skill_model": "sk",
        "endpoint": {"base_url": "http://a/v1", "api_key_env": "K", "timeout_s": 5.0, "max_tokens": None},
    }
    m = EpisodeConfig.from_dict({"task": "robosuite/lift", "models": old}).models
    assert (m.main.model, m.main.base_url, m.main.api_key_env, m.main.timeout_s) == ("m", "http://a/v1", "K", 5.0)
    assert m.for_role("imagination") is None and m.name_for("skill") == "sk" and m.name_for("grounding") == "m"
    assert m.for_role("main").max_tokens == 0
    flagged = EpisodeConfig.from_dict({"models": {**old, "main": {"model": "flag-m"}}}).models
    assert flagged.main.model == "flag-m" and flagged.main.base_url == "http://a/v1"
    again = EpisodeConfig.from_dict(EpisodeConfig(models=m).to_dict()).models
    assert again == m


def test_check_runnable_names_the_missing_setting():
    """A model pilot without a model, or no task, is refused with the flag to set."""
    with pytest.raises(ConfigError, match="--model NAME or set WAA_MODEL"):
        EpisodeConfig(task="robosuite/lift", pilot=PilotConfig("openai")).check_runnable()
    with pytest.raises(ConfigError, match="no task"):
        EpisodeConfig().check_runnable()
