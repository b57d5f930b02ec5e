"""The Panda hand as boxes in the tool frame, for checking grasp candidates against points.

Tool frame (the TCP convention of :class:`~waa.world.types.RobotState`): origin at the
finger-pad midpoint, +Z the approach direction (from the hand towards the fingertips), +X
the closing direction (the line through both pads), +Y = Z x X.

Default dimensions were measured from the mesh vertices of robosuite's Panda gripper
(``gripper0_hand_collision``, ``gripper0_finger{1,2}_collision``) in the tool frame with the
gripper open: the pads' inner faces are 7.65 cm apart; a finger is 1.5 cm thick over its
last 2.85 cm (to 1.65 cm past the pad centre) and bends out to 2.7 cm thick up to 4.5 cm
behind it; the hand is 20 cm wide along X, 3.8 cm thick along Y where it meets the fingers
(from 2.75 cm behind the TCP) and 6.4 cm thick further back.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class GripperModel:
    """Box model of an open parallel gripper (metres, tool frame; see the module docstring).

    Attributes:
        max_opening: Distance between the pads' inner faces when open.
        finger_half_width: Half extent of a finger along Y.
        finger_tip: Z of the fingertips.
        tip_thickness: Finger extent outward from the inner face (X) near the tip.
        tip_back: Z where the finger's tip segment ends towards the hand.
        knuckle_thickness: Finger extent outward from the inner face behind the tip segment.
        finger_back: Z of a finger's end towards the hand.
        pad_half_width: Half extent of a pad's contact face along Y.
        pad_back: Z where the pads' contact zone begins.
        pad_front: Z where it ends (towards the tips).
        palm_half_x: Half extent of the hand along X.
        neck_half_y: Half extent of the hand along Y where it meets the fingers.
        palm_front: Z of the hand's face towards the fingers.
        neck_back: Z where the hand widens to ``palm_half_y``.
        palm_half_y: Half extent of the hand along Y further back.
        palm_back: Z of the hand's far end.
    """

    max_opening: float = 0.0765
    finger_half_width: float = 0.0105
    finger_tip: float = 0.0165
    tip_thickness: float = 0.015
    tip_back: float = -0.012
    knuckle_thickness: float = 0.027
    finger_back: float = -0.045
    pad_half_width: float = 0.008
    pad_back: float = -0.009
    pad_front: float = 0.013
    palm_half_x: float = 0.101
    neck_half_y: float = 0.019
    palm_front: float = -0.0274
    neck_back: float = -0.05
    palm_half_y: float = 0.032
    palm_back: float = -0.125

    def __post_init__(self) -> None:
        if not 0.01 <= self.max_opening <= 0.3:
            raise ValueError(f"max_opening must lie in [0.01, 0.3] m, got {self.max_opening}")
        if not self.palm_back < self.neck_back < self.palm_front < 0 < self.finger_tip:
            raise ValueError("need palm_back < neck_back < palm_front < 0 < finger_tip (tool +Z points at the tips)")
        if not self.finger_back < self.tip_back < self.finger_tip or not self.pad_back < self.pad_front:
            raise ValueError("need finger_back < tip_back < finger_tip and pad_back < pad_front")
        sizes = ("finger_half_width", "tip_thickness", "knuckle_thickness", "pad_half_width", "palm_half_x")
        for name in (*sizes, "neck_half_y", "palm_half_y"):
            if getattr(self, name) <= 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")

    def body_boxes(
        self, inflate: float = 0.0, sweep: float = 0.0, tip_inflate: float | None = None
    ) -> list[NDArray[np.float64]]:
        """Fingers and hand as ``[lo, hi]`` boxes (2, 3), grown by ``inflate`` (by
        ``tip_inflate`` past the fingertips, default the same) and extended back along -Z
        by ``sweep`` (the straight approach they travel)."""
        h, w = 0.5 * self.max_opening, self.finger_half_width
        tip = inflate if tip_inflate is None else tip_inflate
        boxes = []
        for s in (1.0, -1.0):
            for thick, z0, z1, z1_grow in (
                (self.tip_thickness, self.tip_back, self.finger_tip, tip),
                (self.knuckle_thickness, self.finger_back - sweep, self.tip_back, inflate),
            ):
                x0, x1 = sorted((s * h, s * (h + thick)))
                boxes.append(
                    np.array([[x0 - inflate, -w - inflate, z0 - inflate], [x1 + inflate, w + inflate, z1 + z1_grow]])
                )
        px = self.palm_half_x + inflate
        boxes.append(
            np.array(
                [
                    [-px, -self.neck_half_y - inflate, self.neck_back - inflate],
                    [px, self.neck_half_y + inflate, self.palm_front + inflate],
                ]
            )
        )
        boxes.append(
            np.array(
                [
                    [-px, -self.palm_half_y - inflate, self.palm_back - sweep],
                    [px, self.palm_half_y + inflate, self.neck_back + inflate],
                ]
            )
        )
        # the approach sweeps the thin front of the hand backwards as well
        if sweep > 0:
            boxes.append(
                np.array(
                    [
                        [-px, -self.neck_half_y - inflate, self.neck_back - sweep],
                        [px, self.neck_half_y + inflate, self.neck_back],
                    ]
                )
            )
        return boxes

    def gap_box(self, inflate: float = 0.0, sweep: float = 0.0) -> NDArray[np.float64]:
        """The space between the open fingers (what closing would pinch)."""
        h = 0.5 * self.max_opening
        lo = np.array([-h, -self.finger_half_width - inflate, self.finger_back - sweep])
        hi = np.array([h, self.finger_half_width + inflate, self.finger_tip])
        return np.stack([lo, hi])

    def pad_zone(self) -> NDArray[np.float64]:
        """Where object points end up between the pads' contact faces."""
        h = 0.5 * self.max_opening
        return np.array([[-h, -self.pad_half_width, self.pad_back], [h, self.pad_half_width, self.pad_front]])


def in_box(q: NDArray[np.float64], box: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Which tool-frame points ``q`` (N, 3) lie in ``box`` ``[lo, hi]``."""
    return np.all((q >= box[0]) & (q <= box[1]), axis=1)


def box_distance(q: NDArray[np.float64], box: NDArray[np.float64]) -> NDArray[np.float64]:
    """Euclidean distance of points ``q`` (N, 3) to ``box`` (0 inside)."""
    c, h = 0.5 * (box[0] + box[1]), 0.5 * (box[1] - box[0])
    return np.linalg.norm(np.maximum(np.abs(q - c) - h, 0.0), axis=1)
