"""Replaying a demonstration file's simulator states in the matching world of ours.

Every timestep's flattened MuJoCo state (``data/demo_N/states``) is restored, with the gripper
command of its action, in the world :mod:`~waa.skills.demos.replay_match` picked: a LIBERO task's
own scene, or a robosuite demonstration's own ``model_file`` (checked by
:mod:`~waa.skills.demos.model_xml`). Each restored state is read by the same
:class:`~waa.skills.demos.sim_probe.StateProbe` as our traces' states: TCP pose and finger opening,
and privileged contacts, object poses, supports and scene joints. One world per task is kept
across the demonstrations read together (building a LIBERO scene takes seconds).
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Iterator
from typing import Any

import numpy as np

from waa.skills.demos.errors import DemoError
from waa.skills.demos.model_xml import checked_model_xml
from waa.skills.demos.replay_match import WorldMatch
from waa.skills.demos.sim_probe import StateProbe
from waa.skills.demos.types import DemoFrame
from waa.traces.errors import RecordedDataError


class Replayer:
    """The worlds replays are restored in: one at a time, reused while the task stays the same.

    Attributes:
        seconds: Wall time spent so far building worlds (``build``), restoring and reading states
            (``replay``) and composing boundary Canvases (``canvas``).
    """

    def __init__(self) -> None:
        self._probe: StateProbe | None = None
        self.seconds = {"build": 0.0, "replay": 0.0, "canvas": 0.0}

    @contextlib.contextmanager
    def timed(self, stage: str) -> Iterator[None]:
        """Count the time spent inside towards ``seconds[stage]``."""
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.seconds[stage] += time.perf_counter() - t0

    def probe(self, match: WorldMatch, model_xml: object | None, where: str) -> StateProbe:
        """The probe for a demonstration of ``match.task`` (rebuilt with its own model, when it has one).

        Raises:
            DemoError: If the model XML is refused or the world cannot be built from it.
        """
        from waa.world import WorldError

        if match.task is None:
            raise DemoError(f"{where}: not replayed: {match.how}")
        xml = None
        if match.family == "robosuite" and model_xml is not None:
            try:
                xml = checked_model_xml(model_xml, f"{where} model_file")
            except RecordedDataError as e:
                raise DemoError(str(e)) from None
        try:
            if (
                self._probe is not None
                and self._probe.task == match.task
                and (xml is None) == (self._probe.model_xml is None)
            ):
                if xml is not None:
                    with self.timed("build"):
                        self._probe.load_model(xml)
                return self._probe
            self.close()
            with self.timed("build"):
                self._probe = StateProbe(match.task, 0, model_xml=xml)
        except WorldError as e:
            self._probe = None
            raise DemoError(f"{where}: cannot build our {match.task} world to replay it in ({e})") from None
        return self._probe

    def close(self) -> None:
        if self._probe is not None:
            self._probe.close()
            self._probe = None

    def __enter__(self) -> Replayer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def replay_frames(probe: StateProbe, states: np.ndarray, actions: np.ndarray, where: str) -> list[DemoFrame]:
    """One frame per timestep: the action, its gripper command, and what the restored state shows.

    Args:
        states: ``(T, S)`` flattened MuJoCo states (``[time, qpos, qvel]``).
        actions: ``(T, A)`` actions; the last column is the gripper command (-1 open, +1 close).

    Raises:
        DemoError: If the states do not fit the world (another scene or robot).
    """
    from waa.world import WorldError

    frames = []
    for t in range(len(states)):
        closed = bool(actions[t, -1] > 0)
        try:
            proprio, privileged = probe.read(probe.snapshot(states[t], closed))
        except WorldError as e:
            raise DemoError(f"{where}: state {t} does not fit our {probe.task} world: {e}") from None
        f = DemoFrame(t, action={"vector": [round(float(v), 5) for v in actions[t]], "moved_robot": True})
        f.gripper_closed = closed
        f.ee_position, f.ee_quat_xyzw = proprio["ee_position"], proprio["ee_quat_xyzw"]
        f.gripper_opening, f.privileged = proprio["gripper_opening"], privileged
        frames.append(f)
    return frames


def snapshot_at(probe: StateProbe, states: np.ndarray, actions: np.ndarray, t: int) -> dict[str, Any]:
    """The world snapshot of timestep ``t`` (restored again to compose its Canvas)."""
    return probe.snapshot(states[t], bool(actions[t, -1] > 0))
