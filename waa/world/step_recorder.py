"""Sampling a world at a fixed control rate: cameras, joints, TCP pose, gripper and the command.

A :class:`StepRecorder` is a step observer (:mod:`waa.world.steps`): registered on a world, it
takes a sample every ``control rate / hz`` control steps, i.e. at a fixed rate in simulated time
(the simulator advances only while the robot executes, so the stream has no gaps between turns).
Each sample is the state the step's command was chosen in, plus that command. Images are
rendered RGB only, at a small size, without shadows and reflections (about a third of the cost
of a full frame on a CPU), by a renderer of the recorder's own, so the Canvas's renderers are
left as they were; nothing the recorder does changes the simulation (rendering reads the state).

Full buffers (``chunk_len`` samples) go to ``sink``; :meth:`StepRecorder.take` hands over the rest
(the episode loop does so after every turn, so a killed episode keeps every turn it finished).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import mujoco
import numpy as np
from numpy.typing import NDArray

from waa.world.base import World
from waa.world.camera import Camera
from waa.world.errors import WorldError
from waa.world.render import MujocoRenderer
from waa.world.steps import StepCommand

#: One chunk of samples: arrays with the sample on the first axis; images under ``image/<camera>``.
StepChunk = dict[str, NDArray[Any]]
IMAGE_PREFIX = "image/"

DEFAULT_CAMERAS = ("agentview", "robot0_eye_in_hand")


def control_rate(world: World) -> float:
    """The world's control rate (Hz): the rate its controller is stepped at."""
    cfg = getattr(world, "config", None)
    rate = getattr(cfg, "control_freq", None)
    if rate is None:
        raise WorldError(f"{type(world).__name__} does not say its control rate; steps cannot be recorded")
    return float(rate)


def steps_between_samples(hz: float, rate: float) -> int:
    """Control steps from one sample to the next, for ``hz`` samples per second at control ``rate``.

    Raises:
        WorldError: If ``hz`` is not positive or does not divide the control rate (a fixed rate in
            sim time needs a whole number of control steps between samples).
    """
    if not hz > 0:
        raise WorldError(f"the recording rate must be positive, got {hz}")
    every = rate / hz
    if hz > rate or abs(every - round(every)) > 1e-9:
        divisors = [d for d in range(1, int(rate) + 1) if rate % d == 0]
        rates = ", ".join(f"{rate / d:g}" for d in divisors)
        raise WorldError(f"recording rate {hz:g} Hz must divide the control rate {rate:g} Hz: one of {rates}")
    return int(round(every))


class StepRecorder:
    """Samples a world at ``hz`` (sim time) while it executes.

    Args:
        hz: Samples per second of simulated time; must divide the world's control rate.
        cameras: Scene cameras rendered per sample.
        size: Edge of the square images (px).
        chunk_len: Samples buffered before they go to ``sink``.
        sink: Receives each full chunk (``None``: chunks wait for :meth:`take`).
    """

    def __init__(
        self,
        hz: float,
        cameras: Sequence[str] = DEFAULT_CAMERAS,
        size: int = 128,
        chunk_len: int = 200,
        sink: Callable[[StepChunk], None] | None = None,
    ) -> None:
        if size < 8 or size > 1024:
            raise WorldError(f"recorded image size must be 8..1024 px, got {size}")
        if chunk_len < 1:
            raise WorldError(f"chunk_len must be >= 1, got {chunk_len}")
        self.hz = float(hz)
        self.cameras = tuple(cameras)
        self.size = int(size)
        self.chunk_len = int(chunk_len)
        self.sink = sink
        self.every = 1
        self.control_hz = 0.0
        self.samples = 0
        self._steps = 0
        self._rows: list[dict[str, Any]] = []
        self._detach: Callable[[], None] | None = None
        self._renderer: MujocoRenderer | None = None
        #: Why sampling stopped, if it failed (the episode goes on unrecorded from there).
        self.error: str | None = None

    def attach(self, world: World) -> None:
        """Start sampling ``world`` at its next control step.

        Raises:
            WorldError: For a rate that does not divide the control rate, or an unknown camera.
        """
        self.control_hz = control_rate(world)
        self.every = steps_between_samples(self.hz, self.control_hz)
        for name in self.cameras:
            world.camera(name, self.size, self.size)  # an unknown camera is refused here, not mid-episode
        model, T_world_base = getattr(world, "model", None), getattr(world, "T_world_base", None)
        if isinstance(model, mujoco.MjModel) and T_world_base is not None:
            self._renderer = MujocoRenderer(model, T_world_base)
        self._detach = world.add_step_observer(self)

    def detach(self) -> None:
        """Stop sampling and free the renderer (idempotent)."""
        if self._detach is not None:
            self._detach()
            self._detach = None
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __call__(self, world: World, command: StepCommand) -> None:
        step, self._steps = self._steps, self._steps + 1
        if step % self.every or self.error is not None:
            return
        try:
            self._sample(world, command)
        except Exception as e:  # a recording failure (GL, disk) must never change the episode: stop recording
            self.error = f"{type(e).__name__}: {e}"

    def _sample(self, world: World, command: StepCommand) -> None:
        robot = world.robot_state()
        row: dict[str, Any] = {
            "t": world.sim_time,
            "joint_positions": robot.joint_positions,
            "gripper_opening": robot.gripper_opening,
            "tcp_position": robot.tcp_position,
            "tcp_quat_xyzw": robot.tcp_quat_xyzw,
            "joint_target": command.joint_target,
            "gripper_closed": command.gripper_closed,
            "env_action": command.env_action,
        }
        for name in self.cameras:
            row[IMAGE_PREFIX + name] = self._rgb(world, world.camera(name, self.size, self.size))
        self._rows.append(row)
        self.samples += 1
        if len(self._rows) >= self.chunk_len and self.sink is not None:
            self.sink(self._stack())

    def _rgb(self, world: World, camera: Camera) -> NDArray[np.uint8]:
        """Colour only, one pass without shadows and reflections (any other world: its own render)."""
        if self._renderer is None:
            return world.render(camera).rgb
        r = self._renderer._renderer(camera.width, camera.height)
        r.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        r.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        data = world.data  # type: ignore[attr-defined]
        return self._renderer.render(data, camera, rgb=True, depth=False).rgb

    def take(self) -> StepChunk | None:
        """The samples not yet handed over, stacked (``None`` when there are none)."""
        return self._stack() if self._rows else None

    def _stack(self) -> StepChunk:
        rows, self._rows = self._rows, []
        out: StepChunk = {}
        for key in rows[0]:
            values = [r[key] for r in rows]
            if key.startswith(IMAGE_PREFIX):
                out[key] = np.stack(values).astype(np.uint8)
            elif key == "gripper_closed":
                out[key] = np.asarray(values, dtype=bool)
            else:
                out[key] = np.asarray(values, dtype=np.float64)
        return out
