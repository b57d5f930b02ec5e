"""Control-rate recording of an episode (``--record-steps HZ``): its config and its wiring.

The world's :class:`~waa.world.step_recorder.StepRecorder` samples cameras, joints, TCP pose,
gripper and the commanded action while the robot executes; the traces room's
:class:`~waa.traces.steps.StepsWriter` keeps them in ``steps/`` of the episode folder. This module
joins the two for :func:`waa.episode.loop.run_episode`. Off by default, and then nothing is
attached to the world.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from pathlib import Path

from waa.config_codec import ConfigError
from waa.config_flags import FloatArg, IntArg, flag
from waa.traces.steps import StepsHeader, StepsWriter
from waa.world.base import World
from waa.world.errors import WorldError
from waa.world.step_recorder import DEFAULT_CAMERAS, StepChunk, StepRecorder


@dataclass(frozen=True)
class RecordStepsConfig:
    """Control-rate recording into ``steps/`` (see :mod:`waa.traces.steps` for the layout).

    Attributes:
        hz: Samples per second of sim time (must divide the control rate, 20 Hz); ``None``: off.
        size: Edge of the recorded square camera images (px).
        cameras: Scene cameras recorded (the agent view and the wrist camera by default).
        jpeg_quality: JPEG quality of the recorded frames.
        chunk_len: Most samples per chunk file (a turn's samples are one chunk, split when longer).
    """

    hz: float | None = field(
        default=None,
        metadata=flag(
            "--record-steps",
            "record cameras, joints, TCP, gripper and action at HZ (sim time) into steps/",
            type=FloatArg(0, 1000, lo_open=True),
        ),
    )
    size: int = field(
        default=128,
        metadata=flag("--record-steps-size", "edge of the recorded camera images, px", type=IntArg(8, 1024)),
    )
    cameras: tuple[str, ...] = DEFAULT_CAMERAS
    jpeg_quality: int = 90
    chunk_len: int = 200

    def __post_init__(self) -> None:
        if self.hz is not None and not 0 < self.hz <= 1000:
            raise ConfigError(f"record_steps.hz must be in (0, 1000] Hz, got {self.hz}")
        if not 8 <= self.size <= 1024:
            raise ConfigError(f"record_steps.size must be 8..1024 px, got {self.size}")
        if not self.cameras or len(set(self.cameras)) != len(self.cameras):
            raise ConfigError(f"record_steps.cameras must name distinct cameras, got {list(self.cameras)}")
        if not 1 <= self.jpeg_quality <= 95:
            raise ConfigError(f"record_steps.jpeg_quality must be 1..95, got {self.jpeg_quality}")
        if self.chunk_len < 1:
            raise ConfigError(f"record_steps.chunk_len must be >= 1, got {self.chunk_len}")


class StepRecording:
    """One episode's recording: the recorder on the world now, the writer on the folder from the first write.

    It is started before the episode writer, so a world that cannot be recorded so stops the
    episode before anything is written; the stream's files are written only after the episode
    writer has made (or emptied) the folder.

    Args:
        world: The episode's world.
        folder: The episode folder.
        config: What to record (``hz`` set).
        first_turn: Number of the first turn (a branch continues its parent's numbering).

    Raises:
        ConfigError: If the world cannot be recorded so (a rate that does not divide its control
            rate, an unknown camera).
    """

    def __init__(self, world: World, folder: str | Path, config: RecordStepsConfig, first_turn: int = 1) -> None:
        if config.hz is None:
            raise ConfigError("record_steps.hz is off: nothing to record")
        self.config = config
        self.folder = Path(folder)
        self.recorder = StepRecorder(config.hz, config.cameras, config.size, config.chunk_len, self._write)
        try:
            self.recorder.attach(world)
        except WorldError as e:
            raise ConfigError(f"--record-steps: {e}") from None
        self.writer: StepsWriter | None = None
        self.turn = first_turn  # the turn now executing: the samples the sink gets belong to it

    def _writer(self) -> StepsWriter:
        if self.writer is None:
            c = self.config
            header = StepsHeader(float(c.hz or 0), self.recorder.control_hz, list(c.cameras), c.size)
            self.writer = StepsWriter(self.folder, header, c.jpeg_quality)
        return self.writer

    def _write(self, chunk: StepChunk) -> None:
        self._writer().write(chunk, self.turn)

    def end_turn(self, turn: int) -> None:
        """Write the rest of the samples of ``turn`` (the turn that just ended)."""
        self.turn = turn
        chunk = self.recorder.take()
        writer = self._writer()
        if chunk is not None:
            writer.write(chunk, turn)
        self.turn = turn + 1

    def close(self) -> None:
        """Write what is left and detach from the world (idempotent; no files if no turn ended).

        A recording that failed (rendering, disk) warns here instead of failing the episode, whose
        trace is written after this.
        """
        try:
            chunk = self.recorder.take()
            if chunk is not None:
                self._writer().write(chunk, self.turn)
        except OSError as e:
            self.recorder.error = self.recorder.error or f"{type(e).__name__}: {e}"
        finally:
            self.recorder.detach()
        if self.recorder.error:
            warnings.warn(f"{self.folder}: control-rate recording stopped early: {self.recorder.error}", stacklevel=2)


def start_recording(
    world: World, folder: str | Path, config: RecordStepsConfig, first_turn: int = 1
) -> StepRecording | None:
    """The episode's recording, attached to ``world``; ``None`` (nothing attached) when ``config.hz`` is off."""
    return None if config.hz is None else StepRecording(world, folder, config, first_turn)
