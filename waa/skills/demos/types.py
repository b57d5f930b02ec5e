"""A demonstration as a list of frames, whatever it was read from (our traces, LIBERO/robomimic/robosuite HDF5).

A *frame* is one observation of the demonstration: for our traces one turn (the Canvas and the
simulator state the pilot saw before acting), for an HDF5 demonstration one recorded timestep
(replayed in our world when the file keeps simulator states: then with a Canvas at every segment
boundary).
Everything a real robot would not know (contacts, object poses, supports) is kept apart in
:class:`PrivilegedObs`, so every consumer can tell evidence from the simulator's ground truth.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray


@dataclass
class PrivilegedObs:
    """Simulator ground truth at one frame (never available on a real robot).

    Attributes:
        contacts: Every pair of distinct labels in contact (robot, table, objects, fixtures), sorted.
        finger_contacts: Labels each finger pad touches, ``[pad1, pad2]``.
        object_positions: Base-frame position of every movable object.
        supports: For each movable object, the labels it rests on (contacts below its centre).
        joints: Position of every scene joint that is no robot or free joint (drawer slides in m,
            knobs and doors in rad), by MuJoCo joint name.
    """

    contacts: list[tuple[str, str]] = field(default_factory=list)
    finger_contacts: list[list[str]] = field(default_factory=lambda: [[], []])
    object_positions: dict[str, list[float]] = field(default_factory=dict)
    supports: dict[str, list[str]] = field(default_factory=dict)
    joints: dict[str, float] = field(default_factory=dict)

    def touching_robot(self) -> set[str]:
        """Labels the robot touches."""
        return {b if a == "robot" else a for a, b in self.contacts if "robot" in (a, b) and a != b}

    def pinched(self) -> set[str]:
        """Labels touched by both finger pads (held between the fingers)."""
        a, b = self.finger_contacts
        return set(a) & set(b)


@dataclass
class DemoFrame:
    """One observation of a demonstration.

    Attributes:
        index: Frame number in the source (trace: the 1-based turn; HDF5: the 0-based timestep).
        ee_position: End-effector (TCP) position, base frame, m; ``None`` when unknown.
        ee_quat_xyzw: End-effector orientation; ``None`` when unknown.
        gripper_opening: Finger opening (m) from proprioception or the tool's feedback.
        gripper_closed: The commanded gripper state at this frame.
        action: What was done from this frame: trace ``{"tool", "arguments", "ok", "message", "moved_robot",
            "touched"}`` (``touched``: what the robot hit on the way, from the simulator: privileged);
            HDF5 ``{"vector": [...]}``.
        image: Image reference: a path relative to the demonstration folder (a trace's Canvas), a dataset
            frame (``data/demo_0/obs/agentview_rgb#12``), the name a replay's boundary Canvas is written under
            (``canvas/frame_000012.png``, see :attr:`Demonstration.canvases`), or ``None``.
        privileged: Simulator ground truth, when the reader restored the state.
        partial: The frame was not observed but inferred from the previous action's feedback
            (a trace's state after its last turn is not recorded).
        calibration: The Canvas calibration (panel names, rectangles, cameras) of a trace frame or of a
            replay's boundary frame.
    """

    index: int
    ee_position: list[float] | None = None
    ee_quat_xyzw: list[float] | None = None
    gripper_opening: float | None = None
    gripper_closed: bool | None = None
    action: dict[str, Any] = field(default_factory=dict)
    image: str | None = None
    privileged: PrivilegedObs | None = None
    partial: bool = False
    calibration: dict[str, Any] | None = field(default=None, repr=False)

    @property
    def moved(self) -> bool:
        """Whether the action taken from this frame moved the robot or its gripper."""
        return bool(self.action.get("moved_robot", True))


@dataclass(frozen=True)
class ReplayCanvas:
    """The Canvas of a replayed frame, composed in our world from the restored state.

    Attributes:
        png: The Canvas image, PNG-encoded.
        calibration: ``Canvas.calibration()``: every panel's rectangle and camera.
    """

    png: bytes = field(repr=False)
    calibration: dict[str, Any] = field(repr=False)


@dataclass
class Demonstration:
    """One demonstration, ready for segmentation and the Learner.

    Attributes:
        source: ``trace`` or ``hdf5``.
        path: The episode folder or the HDF5 file.
        name: A name unique among the demonstrations read together (folder name, ``file#demo_3``).
        instruction: The task in words.
        frames: Every frame, in order.
        task: Registry task name, if known.
        pilot: Who demonstrated: ``scripted``, ``human``, ``openai`` ... or ``expert`` for HDF5 files.
        success: The benchmark's verdict, ``None`` when unknown.
        privileged_sources: What simulator ground truth the reader (or the recording) used.
        parent: For a branched episode, ``{"run_dir", "turn"}`` of the episode it started from.
        image_loader: Loads the image of a frame (``None`` when it has none).
        replay: For a demonstration replayed in our world: ``{"task", "how"}`` (the registry task and what
            in the file picked it).
        canvases: A replay's Canvas at every segment boundary, by frame.
        notes: What the reader could not do, one line each (e.g. why a file was not replayed).
    """

    source: str
    path: Path
    name: str
    instruction: str
    frames: list[DemoFrame]
    task: str | None = None
    pilot: str = "unknown"
    success: bool | None = None
    privileged_sources: list[str] = field(default_factory=list)
    parent: dict[str, Any] | None = None
    image_loader: Callable[[DemoFrame], NDArray[np.uint8] | None] | None = field(default=None, repr=False)
    replay: dict[str, str] | None = None
    canvases: dict[int, ReplayCanvas] = field(default_factory=dict, repr=False)
    notes: list[str] = field(default_factory=list)

    def frame(self, index: int) -> DemoFrame:
        """The frame with source number ``index``."""
        for f in self.frames:
            if f.index == index:
                return f
        raise KeyError(f"{self.name} has no frame {index} (frames {self.frames[0].index}..{self.frames[-1].index})")

    def load_image(self, index: int) -> NDArray[np.uint8] | None:
        """RGB image (H, W, 3) of frame ``index``, ``None`` when the frame has none."""
        if index in self.canvases:
            import io

            from PIL import Image

            with Image.open(io.BytesIO(self.canvases[index].png)) as im:  # our own PNG, made by the replay
                return np.asarray(im.convert("RGB"))
        if self.image_loader is None:
            return None
        return self.image_loader(self.frame(index))

    @property
    def frame_indices(self) -> list[int]:
        return [f.index for f in self.frames]
