"""How many demonstrations of each task a read takes (the paper learned from one per LIBERO-90 task)."""

from __future__ import annotations

#: ``per_task`` value that takes every demonstration.
ALL = -1


class TaskQuota:
    """At most ``per_task`` demonstrations of each task, counted across the files of one read.

    Args:
        per_task: The most demonstrations of one task (:data:`ALL`: no limit).
    """

    def __init__(self, per_task: int = ALL) -> None:
        if per_task != ALL and per_task < 1:
            raise ValueError(f"per_task must be >= 1 (or ALL), got {per_task}")
        self.per_task = per_task
        self.taken: dict[str, int] = {}

    def take(self, task: str, available: int) -> int:
        """How many of ``available`` demonstrations of ``task`` to take now (they are counted as taken)."""
        left = available if self.per_task == ALL else max(0, self.per_task - self.taken.get(task, 0))
        n = min(available, left)
        self.taken[task] = self.taken.get(task, 0) + n
        return n
