"""Synthetic result rows for the table and results tests."""

from waa.eval import EpisodeRow


def row(task: str, init: int, success: bool, **kw) -> EpisodeRow:
    split = task if task.startswith("robosuite/") else task.rsplit("/", 1)[0]
    d = dict(
        turns=5, physical_ops=3, wall_s=10.0, status="finished", failure_reason=None if success else "goal not reached"
    )
    d.update(kw)
    return EpisodeRow(task=task, split=split, init_index=init, episode=0, pilot="scripted", success=success, **d)
