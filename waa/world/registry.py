"""Task registry: stable names for every benchmark task.

Names are ``<family>/<suite>/<index>`` for LIBERO (``libero_pro/spatial_swap/3``,
``libero/90/12``) and ``robosuite/<task>`` for robosuite (``robosuite/restack``).
"""

from __future__ import annotations

import difflib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from waa.world.errors import InitIndexError, UnknownTaskError


@dataclass(frozen=True)
class TaskSpec:
    """A registered task.

    Attributes:
        name: Stable registry name.
        family: Which world runs it (``libero_pro``, ``libero`` or ``robosuite``).
        suite: Suite within the family (``spatial_swap``, ``90``, ``robosuite``).
        index: Task index within the suite.
        instruction: Natural-language goal (for LIBERO: from the parsed BDDL problem).
        num_init_states: Valid init indices are ``0 .. num_init_states - 1``.
        source: Family-specific data needed to build the task (file paths, env class).
    """

    name: str
    family: str
    suite: str
    index: int
    instruction: str
    num_init_states: int
    source: dict[str, Any] = field(default_factory=dict, compare=False, hash=False)

    @property
    def suite_name(self) -> str:
        """``family/suite`` (``robosuite`` for robosuite tasks)."""
        return self.family if self.family == self.suite else f"{self.family}/{self.suite}"

    def check_init_index(self, init_index: int) -> int:
        if not isinstance(init_index, int) or isinstance(init_index, bool):
            raise InitIndexError(f"init index must be an integer, got {init_index!r}")
        if not 0 <= init_index < self.num_init_states:
            raise InitIndexError(
                f"init index {init_index} is out of range for {self.name}: "
                f"valid indices are 0..{self.num_init_states - 1}"
            )
        return init_index


_TASKS: dict[str, TaskSpec] = {}
_LOADERS: list[Callable[[], list[TaskSpec]]] = []
_loaded = False


def register_loader(loader: Callable[[], list[TaskSpec]]) -> None:
    """Add a function that returns task specs; loaders run lazily on first lookup."""
    global _loaded
    _LOADERS.append(loader)
    _loaded = False


def _ensure_loaded() -> None:
    global _loaded
    if _loaded:
        return
    for loader in _LOADERS:
        for spec in loader():
            _TASKS[spec.name] = spec
    _loaded = True


def all_tasks(suite: str | None = None) -> list[TaskSpec]:
    """Registered tasks, optionally only those of one suite (``libero_pro/goal_task``,
    ``libero_pro``, ``robosuite`` …: any prefix of the name up to a ``/``)."""
    _ensure_loaded()
    tasks = list(_TASKS.values())
    if suite is None:
        return tasks
    prefix = suite.strip("/")
    picked = [t for t in tasks if t.name == prefix or t.name.startswith(prefix + "/")]
    if not picked:
        raise UnknownTaskError(f"unknown suite {suite!r}; suites are: {', '.join(suite_names())}")
    return picked


def suite_names() -> list[str]:
    _ensure_loaded()
    return sorted({t.suite_name for t in _TASKS.values()})


def get_task(name: str) -> TaskSpec:
    """Look a task up by name; an unknown name lists the closest valid ones."""
    _ensure_loaded()
    if name in _TASKS:
        return _TASKS[name]
    close = difflib.get_close_matches(name, list(_TASKS), n=5, cutoff=0.5)
    hint = f"; closest: {', '.join(close)}" if close else f"; suites are: {', '.join(suite_names())}"
    raise UnknownTaskError(f"unknown task {name!r}{hint} (list them with `waa tasks`)")
