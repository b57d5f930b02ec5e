"""Settings of one evaluation run: which episodes, which pilot, which harness, how to run them."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from waa.config_codec import ConfigError, from_dict, to_dict
from waa.config_flags import key_value
from waa.episode.config import EpisodeConfig
from waa.eval.errors import EvalConfigError


@dataclass(frozen=True)
class EvalConfig:
    """One evaluation: the episodes, the pilot, the harness settings and the execution.

    Attributes:
        out: Results folder (``run.json``, ``results.jsonl``, ``episodes/``, reports).
        suites: Suites or suite prefixes (``libero_pro``, ``libero_pro/object_swap``, ``robosuite``).
        tasks: Individual task names, added to the suites' tasks.
        episodes_per_task: Episodes per task (the paper: 6, i.e. 60 per ten-task split).
        inits: Explicit init indices used for every task (overrides ``seed``; length must
            cover ``episodes_per_task``).
        seed: Picks distinct init indices per task deterministically (see :func:`~waa.eval.plan.choose_inits`).
        init_offset: Skip the first N init states of each task's seeded draw (episodes no run of N
            episodes with the same seed used: a student's out-of-domain set).
        episode: The episode document every episode runs with (pilot, harness, models, skills);
            each worker fills in task, init and folder and rebuilds the episode from it.
        pilot_modules: Modules imported in each worker before the pilot is made (third-party pilots).
        watchdog_s: Wall-clock limit of one episode's process; past it the process is killed and
            the episode recorded as ``timeout`` (default: ``max_wall_s`` + 300 s for start-up
            and the scene build).
        workers: Episodes run at once: local processes (default 1), or in-flight Ray tasks
            (default: the cluster's CPUs / ``ray_cpus``).
        episodes_per_process: Consecutive episodes of one task that share a process (1 = a fresh
            process per episode, the paper's protocol).
        ray_address: Run on a Ray cluster (``auto`` or ``HOST:PORT``; ``local`` starts one here).
        ray_cpus: CPUs Ray reserves per episode.
        retry_crashed: Re-run episodes whose process crashed or timed out in an earlier attempt.
    """

    out: str
    suites: tuple[str, ...] = ()
    tasks: tuple[str, ...] = ()
    episodes_per_task: int = 6
    inits: tuple[int, ...] | None = None
    seed: int = 0
    init_offset: int = 0
    episode: EpisodeConfig = field(default_factory=EpisodeConfig)
    pilot_modules: tuple[str, ...] = ()
    watchdog_s: float | None = None
    workers: int | None = None
    episodes_per_process: int = 1
    ray_address: str | None = None
    ray_cpus: float = 1.0
    retry_crashed: bool = False

    def __post_init__(self) -> None:
        if not self.suites and not self.tasks:
            raise EvalConfigError("choose what to evaluate: --suite (e.g. libero_pro, robosuite) or --tasks")
        if self.workers is not None and self.workers < 1:
            raise EvalConfigError(f"workers must be >= 1, got {self.workers}")
        if self.init_offset < 0:
            raise EvalConfigError(f"init_offset must be >= 0, got {self.init_offset}")
        for name in ("episodes_per_task", "episodes_per_process"):
            if getattr(self, name) < 1:
                raise EvalConfigError(f"{name} must be >= 1, got {getattr(self, name)}")
        if self.watchdog_s is not None and not self.watchdog_s > 0:
            raise EvalConfigError(f"watchdog_s must be positive, got {self.watchdog_s}")
        if self.inits is not None:
            if len(self.inits) < self.episodes_per_task:
                raise EvalConfigError(
                    f"--inits gives {len(self.inits)} indices but --episodes asks for {self.episodes_per_task}"
                )
            if len(set(self.inits)) != len(self.inits):
                raise EvalConfigError(f"--inits repeats an index: {list(self.inits)}")
        if not self.ray_cpus > 0:
            raise EvalConfigError(f"ray_cpus must be positive, got {self.ray_cpus}")

    @property
    def pilot(self) -> str:
        return self.episode.pilot.type

    @property
    def pilot_options(self) -> dict[str, Any]:
        return dict(self.episode.pilot.options)

    @property
    def max_wall_s(self) -> float:
        return self.episode.harness.control.max_wall_s

    def episode_config(self, task: str, init_index: int, folder: str) -> EpisodeConfig:
        """The document of one episode: the template with its task, init and folder."""
        return from_dict(EpisodeConfig, {**self.episode.to_dict(), "task": task, "init": init_index, "out": folder})

    @classmethod
    def from_record(cls, record: dict[str, Any]) -> EvalConfig:
        """Rebuild from :meth:`to_record` (``run.json``)."""
        try:
            return from_dict(cls, record)
        except ConfigError as e:
            raise EvalConfigError(str(e)) from None

    @property
    def watchdog_limit_s(self) -> float:
        return self.watchdog_s if self.watchdog_s is not None else self.max_wall_s + 300.0

    @property
    def run_dir(self) -> Path:
        return Path(self.out)

    def identity(self) -> dict[str, Any]:
        """Settings that make two runs comparable; a resumed run must match them exactly."""
        episode = {k: v for k, v in self.episode.to_dict().items() if k not in ("task", "init", "out")}
        return {
            "episode": episode,
            "pilot_modules": list(self.pilot_modules),
            "episodes_per_process": self.episodes_per_process,
        }

    def to_record(self) -> dict[str, Any]:
        """``run.json`` content (the episode document holds no secrets: keys come from the environment)."""
        return to_dict(self)


def parse_pilot_options(items: list[str] | None) -> dict[str, Any]:
    """``["model=gpt-x", "temperature=0.2"]`` -> ``{"model": "gpt-x", "temperature": 0.2}``.

    Values are read as JSON when they parse (numbers, booleans, lists), else kept as strings
    (:func:`waa.config_flags.key_value`, which ``--pilot-option`` uses when it is parsed).

    Raises:
        EvalConfigError: On an item without ``=`` or with an empty key.
    """
    options: dict[str, Any] = {}
    for item in items or []:
        try:
            key, value = key_value(item)
        except ValueError as e:
            raise EvalConfigError(f"pilot option {item!r}: {e}") from None
        options[key] = value
    return options
