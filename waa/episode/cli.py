"""``waa run``: its flags are generated from :class:`~waa.episode.config.EpisodeConfig`.

``waa run TASK [flags]``, ``waa run --config FILE [flags]`` (flags override the file) and
``waa run --branch RUN_DIR --turn N [flags]`` (flags override the parent's config) all end in
the same document, validated by the config classes; any invalid value is one
``waa run: error: ...`` line and exit code 2.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from typing import Any

from waa.config_codec import ConfigError, load_file, set_path, to_dict
from waa.config_flags import IntArg, LookupArg, PathArg, add_flags, check_flags, flag_overrides

#: ``--config FILE``: an episode (or eval) config document.
CONFIG_FILE = PathArg("file", suffixes=(".json", ".yaml", ".yml"))


def _pilot(name: str) -> str:
    from waa.agents.pilot import PILOTS  # read when the flag is parsed: `waa --help` loads no pilot

    PILOTS.get(name)  # an unknown pilot lists the pilots
    return name


#: A registered pilot (for a command that imports no third-party pilot modules first).
PILOT = LookupArg(_pilot, "a pilot: scripted | openai | human")


def add_episode_flags(p: argparse.ArgumentParser, skip: tuple[str, ...] = ()) -> None:
    """Every flag of the episode document (``skip``: dotted paths a command does not use)."""
    from waa.episode.config import EpisodeConfig

    add_flags(p, EpisodeConfig, skip=skip)


def episode_overrides(args: argparse.Namespace) -> dict[str, Any]:
    """The episode flags the user gave, as dotted paths, each checked by its config class.

    Raises:
        ConfigError: For a value its config class refuses, naming the flag (``--max-turns 0: ...``).
    """
    from waa.episode.config import EpisodeConfig

    out = flag_overrides(args)
    check_flags(EpisodeConfig, out)
    return out


def check_startable(config: Any) -> None:
    """Refuse what would only fail once the episode is being built: an unknown task, an init index
    the task does not have, a pilot option the pilot does not take. Nothing expensive is built.

    Raises:
        ConfigError: Naming the flag to change.
    """
    from waa.world import WorldError, get_task

    if config.task:
        try:
            get_task(config.task).check_init_index(config.init)
        except WorldError as e:
            raise ConfigError(str(e)) from None
    _check_pilot_options(config)


def _check_pilot_options(config: Any) -> None:
    """The pilot's options against its constructor: by its signature, or (a built-in pilot taking
    ``**options``, all cheap to build) by building it once; a third-party pilot taking ``**options``
    is checked where the episode builds it."""
    import inspect

    from waa.agents.pilot import PILOTS
    from waa.episode.build import build_pilot

    cls = PILOTS.get(config.pilot.type)
    try:
        params = inspect.signature(cls).parameters
    except (TypeError, ValueError):  # no introspectable signature: the episode's build checks it
        return
    shown = ", ".join(f"{k}={v}" for k, v in config.pilot.options.items())
    if any(p.kind is p.VAR_KEYWORD for p in params.values()):
        if cls.__module__ in PILOTS.builtin:
            try:
                build_pilot(config).close()
            except (TypeError, ValueError) as e:  # an option it does not take (ConfigError), or a bad value
                raise ConfigError(f"--pilot-option {shown}: {str(e).removeprefix('pilot.options: ')}") from None
        return
    takes = [n for n, p in params.items() if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
    unknown = sorted(set(config.pilot.options) - set(takes))
    if unknown:
        raise ConfigError(
            f"--pilot-option {', '.join(unknown)}: the {config.pilot.type} pilot takes no such option; "
            f"its options are: {', '.join(takes) or 'none'}"
        )


def add_run_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--config", metavar="FILE", type=CONFIG_FILE, help="episode config document (.json / .yaml); flags override it"
    )
    p.add_argument(
        "--branch", metavar="RUN_DIR", type=PathArg("dir"), help="continue a recorded episode (with --turn N)"
    )
    p.add_argument(
        "--turn", type=IntArg(1), help="with --branch: the recorded turn to continue from (its state is restored)"
    )
    p.add_argument(
        "--save-config", metavar="FILE", type=PathArg("file", output=True), help="write the resolved config and exit"
    )
    add_episode_flags(p)


def episode_document(args: argparse.Namespace, base: dict[str, Any] | None = None) -> dict[str, Any]:
    """The config document: ``base`` (a file or a parent's config), the flags over it, env filled."""
    from waa.episode.config import EpisodeConfig

    data = dict(base or {})
    for path, value in episode_overrides(args).items():
        set_path(data, path, value)
    cfg = EpisodeConfig.from_dict(data)
    return to_dict(replace(cfg, models=cfg.models.with_env()))


def run_command(args: argparse.Namespace) -> int:
    """Body of ``waa run``."""
    import sys

    from waa.config_codec import dump_file
    from waa.episode.build import pin_skills
    from waa.episode.config import EpisodeConfig

    try:
        if args.branch:
            return _branch(args)
        if args.turn is not None:
            raise ConfigError("--turn needs --branch RUN_DIR")
        base = load_file(args.config) if args.config else {}
        config = EpisodeConfig.from_dict(episode_document(args, base))
        if args.save_config:
            print(dump_file(config, args.save_config))
            return 0
        config.check_runnable()
        check_startable(config)
        config = pin_skills(config)  # a broken skill library is reported here, before anything is built
    except ConfigError as e:
        print(f"waa run: error: {e}", file=sys.stderr)
        return 2
    from waa.episode.loop import run_episode

    print(f"waa run {config.task} --init {config.init} --pilot {config.pilot.type} -> {config.folder}", flush=True)
    try:
        result = run_episode(config, overwrite=True)
    except ConfigError as e:  # found while building the episode's parts (e.g. a pilot option it does not take)
        print(f"waa run: error: {e}", file=sys.stderr)
        return 2
    return _report(result)


def _branch(args: argparse.Namespace) -> int:
    from waa.episode.branch import branch_episode

    if args.turn is None:
        raise ConfigError("--branch needs --turn N")
    if args.config:
        raise ConfigError("--branch takes the parent's config; give changes as flags, not --config")
    overrides = episode_overrides(args)
    print(f"waa run --branch {args.branch} --turn {args.turn} -> continuing", flush=True)
    return _report(branch_episode(args.branch, args.turn, overrides))


def _report(r: Any) -> int:
    verdict = "SUCCESS" if r.success else f"FAILURE ({r.failure_reason})"
    print(f"{verdict}: {r.turns} turns, {r.physical_ops} physical ops, {r.wall_s:.1f} s; ended by {r.terminated_by}")
    print(f"trace: {r.folder}/turns.jsonl   report: {r.folder}/report.html")
    return 0 if r.success else 1
