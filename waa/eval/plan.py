"""Which episodes an evaluation runs: tasks from suites, init indices per task, process batches.

Init indices are deterministic and distinct within a task. By default they are drawn without
replacement from the task's init states with a generator seeded by ``(seed, task)``, so the six
episodes of a task see six different layouts, different tasks get different draws, and the same
command always plans the same episodes (which is what lets a re-run resume).
"""

from __future__ import annotations

import random
from dataclasses import dataclass
from pathlib import Path

from waa.eval.config import EvalConfig
from waa.eval.errors import EvalConfigError
from waa.world.errors import UnknownTaskError
from waa.world.registry import TaskSpec, all_tasks, get_task


@dataclass(frozen=True)
class EpisodeJob:
    """One planned episode.

    Attributes:
        task: Registry task name.
        split: Reporting group: ``libero_pro/object_swap`` for a LIBERO-Pro task, the task
            itself for robosuite (``robosuite/lift``), else the suite.
        init_index: Init-state index.
        episode: 0-based episode number within the task.
    """

    task: str
    split: str
    init_index: int
    episode: int

    @property
    def key(self) -> str:
        """Identity of the episode within a run (task + init)."""
        return f"{self.task}@{self.init_index}"

    def folder(self, run_dir: Path) -> Path:
        return run_dir / "episodes" / self.task.replace("/", "_") / f"init_{self.init_index}"

    def to_record(self) -> dict:
        return {"task": self.task, "split": self.split, "init_index": self.init_index, "episode": self.episode}


def split_of(task: str) -> str:
    """Reporting group of a task name (see :class:`EpisodeJob`)."""
    if task.startswith("robosuite/"):
        return task
    head, _, tail = task.rpartition("/")
    return head if tail.isdigit() and head else task


def choose_inits(
    spec: TaskSpec, n: int, seed: int = 0, inits: tuple[int, ...] | None = None, offset: int = 0
) -> list[int]:
    """``n`` distinct init indices for a task (explicit ``inits`` first, else a seeded draw).

    The draw is a seeded order of all the task's init states, of which the ``n`` after the first
    ``offset`` are taken: a run with more episodes extends a run with fewer, and ``offset`` picks
    init states a run of ``offset`` episodes with the same seed never used (a student's
    out-of-domain episodes against the draws its training episodes came from).

    Raises:
        EvalConfigError: If the task has fewer than ``offset + n`` init states, or an explicit index is out of range.
    """
    if inits is not None:
        picked = list(inits[:n])
        for i in picked:
            if not 0 <= i < spec.num_init_states:
                raise EvalConfigError(f"init index {i} is out of range for {spec.name} (0..{spec.num_init_states - 1})")
        return picked
    if offset + n > spec.num_init_states:
        raise EvalConfigError(
            f"{spec.name} has {spec.num_init_states} init states; cannot plan {n} distinct episodes after {offset}"
        )
    rng = random.Random(f"waa-eval:{seed}:{spec.name}")
    # sampling all of them: the order's first k equal rng.sample(range(N), k) for k >= 6 (the pool method)
    return rng.sample(range(spec.num_init_states), spec.num_init_states)[offset : offset + n]


def selected_tasks(config: EvalConfig) -> list[TaskSpec]:
    """The suites' tasks then the named tasks, each once, in registry order within a suite."""
    seen: dict[str, TaskSpec] = {}
    try:
        for suite in config.suites:
            for spec in all_tasks(suite):
                seen.setdefault(spec.name, spec)
        for name in config.tasks:
            spec = get_task(name)
            seen.setdefault(spec.name, spec)
    except UnknownTaskError as e:
        raise EvalConfigError(str(e)) from None
    return list(seen.values())


def plan_episodes(config: EvalConfig) -> list[EpisodeJob]:
    """Every episode of the run, grouped by task (so batches of one task stay together)."""
    jobs = []
    for spec in selected_tasks(config):
        for k, init in enumerate(
            choose_inits(spec, config.episodes_per_task, config.seed, config.inits, config.init_offset)
        ):
            jobs.append(EpisodeJob(spec.name, split_of(spec.name), init, k))
    return jobs


def make_batches(jobs: list[EpisodeJob], per_process: int) -> list[list[EpisodeJob]]:
    """Consecutive episodes of the same task, at most ``per_process`` per batch (one process each)."""
    batches: list[list[EpisodeJob]] = []
    for job in jobs:
        if batches and len(batches[-1]) < per_process and batches[-1][0].task == job.task:
            batches[-1].append(job)
        else:
            batches.append([job])
    return batches
