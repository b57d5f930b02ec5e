"""Planning: suites to tasks, deterministic varied inits, batches, settings validation."""

import pytest

from waa.config_codec import ConfigError
from waa.episode.config import EpisodeConfig, PilotConfig
from waa.eval import EvalConfig, EvalConfigError, choose_inits, make_batches, parse_pilot_options, plan_episodes
from waa.eval.plan import EpisodeJob, split_of
from waa.harness import HarnessConfig
from waa.world.registry import get_task


def test_default_inits_are_distinct_deterministic_and_not_all_zero():
    """The seeded draw gives distinct, repeatable inits that differ between tasks and seeds."""
    spec = get_task("libero_pro/object_swap/0")
    a = choose_inits(spec, 6, seed=0)
    assert a == choose_inits(spec, 6, seed=0)
    assert len(set(a)) == 6 and all(0 <= i < spec.num_init_states for i in a)
    assert a != list(range(6))
    assert a != choose_inits(spec, 6, seed=1)
    assert a != choose_inits(get_task("libero_pro/object_swap/1"), 6, seed=0)


def test_explicit_inits_are_checked_against_the_task():
    """An out-of-range explicit init index is refused with the valid range."""
    spec = get_task("robosuite/lift")
    assert choose_inits(spec, 2, inits=(3, 1, 7)) == [3, 1]
    with pytest.raises(EvalConfigError, match="out of range"):
        choose_inits(spec, 1, inits=(10_000,))
    with pytest.raises(EvalConfigError, match="distinct"):
        choose_inits(spec, spec.num_init_states + 1)


def test_plan_covers_suites_and_tasks_once():
    """A suite plus one of its own tasks plans each task once, episodes per task as asked."""
    cfg = EvalConfig(
        out="x", suites=("robosuite",), tasks=("robosuite/lift", "libero_pro/goal_task/3"), episodes_per_task=3
    )
    jobs = plan_episodes(cfg)
    assert [j.task for j in jobs[::3]] == [
        "robosuite/lift",
        "robosuite/stack",
        "robosuite/restack",
        "libero_pro/goal_task/3",
    ]
    assert len(jobs) == 12 and len({j.key for j in jobs}) == 12
    assert jobs[-1].split == "libero_pro/goal_task"


def test_paper_protocol_is_sixty_episodes_per_split():
    """Six episodes per task give 60 per LIBERO-Pro split, 360 over the six splits."""
    jobs = plan_episodes(EvalConfig(out="x", suites=("libero_pro",)))
    splits = {j.split for j in jobs}
    assert len(splits) == 6
    assert all(sum(j.split == s for j in jobs) == 60 for s in splits)


def test_unknown_suite_and_bad_settings_are_clear_errors():
    """Unknown suites, empty selections and impossible budgets fail with actionable messages."""
    with pytest.raises(EvalConfigError, match="unknown suite"):
        plan_episodes(EvalConfig(out="x", suites=("libero_prox",)))
    with pytest.raises(EvalConfigError, match="--suite"):
        EvalConfig(out="x")
    with pytest.raises(EvalConfigError, match="episodes_per_process"):
        EvalConfig(out="x", tasks=("robosuite/lift",), episodes_per_process=0)
    with pytest.raises(EvalConfigError, match="--inits gives 1"):
        EvalConfig(out="x", tasks=("robosuite/lift",), inits=(1,), episodes_per_task=2)


def test_batches_keep_one_task_per_process():
    """Batches never mix tasks and hold at most the asked number of episodes."""
    jobs = [EpisodeJob("a/1", "a", i, i) for i in range(3)] + [EpisodeJob("b/1", "b", 0, 0)]
    assert [len(b) for b in make_batches(jobs, 1)] == [1, 1, 1, 1]
    assert [[j.key for j in b] for b in make_batches(jobs, 2)] == [["a/1@0", "a/1@1"], ["a/1@2"], ["b/1@0"]]


def test_split_names():
    """LIBERO-Pro tasks group by split, robosuite tasks stand alone."""
    assert split_of("libero_pro/spatial_swap/7") == "libero_pro/spatial_swap"
    assert split_of("robosuite/restack") == "robosuite/restack"


def test_pilot_options_parse_and_secrets_are_refused():
    """key=value options read JSON values; a secret-looking option is refused (keys come from the environment)."""
    opts = parse_pilot_options(["model=gpt-x", "temperature=0.2", "api_key=sk-123", "stop=[1,2]"])
    assert opts == {"model": "gpt-x", "temperature": 0.2, "api_key": "sk-123", "stop": [1, 2]}
    with pytest.raises(ConfigError, match="api_key look like secrets"):
        PilotConfig(type="scripted", options=opts)
    with pytest.raises(EvalConfigError, match="key=value"):
        parse_pilot_options(["model"])


def test_eval_record_round_trips_with_the_episode_document():
    """run.json holds the whole episode document, and a worker rebuilds the same config from it."""
    episode = EpisodeConfig(harness=HarnessConfig(profile="norm_yx_1000"))
    cfg = EvalConfig(out="x", tasks=("robosuite/lift",), inits=(3,), episodes_per_task=1, episode=episode)
    again = EvalConfig.from_record(cfg.to_record())
    assert again == cfg and again.identity()["episode"]["harness"]["profile"] == "norm_yx_1000"
    one = cfg.episode_config("robosuite/lift", 3, "x/ep")
    assert (one.task, one.init, one.out, one.harness.profile) == ("robosuite/lift", 3, "x/ep", "norm_yx_1000")


def test_a_longer_draw_extends_a_shorter_one_and_the_offset_skips_it():
    """The first k of a task's draw are the same whatever the episode count; an offset gives unseen inits."""
    spec = get_task("libero_pro/goal_swap/4")
    six = choose_inits(spec, 6, seed=3)
    assert choose_inits(spec, 10, seed=3)[:6] == six and choose_inits(spec, 1, seed=3) == six[:1]
    later = choose_inits(spec, 6, seed=3, offset=6)
    assert not set(later) & set(six) and len(set(later)) == 6
    with pytest.raises(EvalConfigError, match="cannot plan 6 distinct episodes after 45"):
        choose_inits(spec, 6, seed=3, offset=45)
