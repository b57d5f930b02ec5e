"""What grounding answers: a :class:`Region` for ``detect_region`` and a :class:`Point`
for ``locate_point``, plus the :class:`Instance` list a pilot chooses from.

Everything is in the robot base frame (metres). Pixels follow the camera convention of
:mod:`waa.world.camera` (``u`` along columns, ``v`` along rows, pixel centres at ``+0.5``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from waa.perception.grounding.sim_names import PRIVILEGED_KEY, ordinal, thing_words
from waa.world.camera import Camera


@dataclass(frozen=True)
class Instance:
    """One thing a query could mean.

    Attributes:
        label: Its name (``akita_black_bowl_2``, ``wooden_cabinet_1/top_drawer_handle``).
        kind: ``object`` (a movable object), ``fixture``, ``part`` (of a fixture) or ``site``
            (a goal region of the benchmark).
        centroid: Centroid of its visible points, ``None`` when nothing of it is visible.
        visible_points: How many of its points the backend saw.
        score: How well the query's words matched (1 = every content word).
        name: What it is called in messages (``the 2nd of 3 akita black bowls from the left in the
            NOW view``): never the simulator's name, which ``label`` is.
        ordinal: Its number among its look-alikes (0 when it has none).
        alike: The look-alikes it is numbered among, in words (``akita black bowls``; empty when none).
    """

    label: str
    kind: str
    centroid: NDArray[np.float64] | None
    visible_points: int
    score: float
    name: str = ""
    ordinal: int = 0
    alike: str = ""

    @property
    def where(self) -> str:
        """``at [x, y, z]`` (its visible centroid) or ``not visible``."""
        return "not visible" if self.centroid is None else "at [" + ", ".join(f"{c:.3f}" for c in self.centroid) + "]"

    def describe(self) -> str:
        """Its name and where it is, for a message (``the plate (at [0.512, -0.110, 0.012])``)."""
        return f"{self.name or 'the ' + thing_words(self.label)} ({self.where})"


def describe_others(instances: list[Instance]) -> str:
    """The instances a query matched besides the chosen one (``instances[0]``), for a message: its own
    look-alikes by their numbers (``the other akita black bowls: the 1st at [..], the 3rd not visible``),
    anything else by name."""
    if len(instances) < 2:
        return ""
    chosen, rest = instances[0], instances[1:]
    same = [a for a in rest if chosen.alike and a.alike == chosen.alike and a.ordinal]
    parts = []
    if same:
        listed = ", ".join(f"the {ordinal(a.ordinal)} {a.where}" for a in sorted(same, key=lambda a: a.ordinal))
        parts.append(f"the other {chosen.alike}: {listed}")
    numbered = {id(a) for a in same}
    parts += [a.describe() for a in rest if id(a) not in numbered]
    return "; ".join(parts)


@dataclass
class Region:
    """A segmented thing in one view, with its visible 3-D points.

    Attributes:
        query: The words that were grounded.
        label: The matched instance (see :class:`Instance`).
        kind: Its kind (see :class:`Instance`).
        points: Visible points of the region (N, 3): from the view's depth and, when the
            backend fuses extra viewpoints, from those too.
        centroid: Mean of ``points``.
        view: The camera ``mask`` and ``bbox`` refer to.
        mask: Pixels of the region in ``view`` (H, W).
        bbox: ``(u_min, v_min, u_max, v_max)`` of ``mask`` in pixels (max exclusive),
            ``None`` when the region is not visible in ``view`` itself.
        context: Other scene points near the region (M, 3), robot excluded: what a grasp
            must not collide with.
        alternatives: Every instance the query matched as well, the chosen one first.
        description: One line for the pilot.
        backend: Name of the grounding backend.
        privileged: Whether simulator-only information produced it.
        notes: Remarks for the pilot (e.g. a spatial qualifier that was left to it).
        name: What messages call it (see :attr:`words`); ``label`` may be a simulator name and is
            never shown to the pilot.
    """

    query: str
    label: str
    kind: str
    points: NDArray[np.float64]
    centroid: NDArray[np.float64]
    view: Camera
    mask: NDArray[np.bool_]
    bbox: tuple[int, int, int, int] | None
    context: NDArray[np.float64]
    alternatives: list[Instance] = field(default_factory=list)
    description: str = ""
    backend: str = ""
    privileged: bool = False
    notes: list[str] = field(default_factory=list)
    name: str = ""

    @property
    def words(self) -> str:
        """What messages call it: :attr:`name`, else the words it was found for."""
        return self.name or f"the region found for {self.query!r}"

    @property
    def box(self) -> NDArray[np.float64]:
        """Axis-aligned bounds ``[min_xyz, max_xyz]`` of :attr:`points` (2, 3)."""
        return np.stack([self.points.min(axis=0), self.points.max(axis=0)])

    def contains(self, points: ArrayLike, margin: float = 0.01) -> NDArray[np.bool_]:
        """Which ``points`` (N, 3) lie inside :attr:`box` grown by ``margin`` (m)."""
        p = np.atleast_2d(np.asarray(points, dtype=np.float64))
        lo, hi = self.box
        return np.all((p >= lo - margin) & (p <= hi + margin), axis=1)

    def summary(self) -> dict:
        """JSON-able facts (for traces and feedback), without the point arrays.

        A privileged backend's simulator names (the matched ``label``, those of the ``alternatives``
        and every instance with its centroid) are under :data:`~waa.perception.grounding.sim_names.PRIVILEGED_KEY`;
        any other backend's ``label`` (made from the query's words) is a plain field.
        """
        out = {
            "query": self.query,
            "name": self.words,
            "kind": self.kind,
            "centroid": [round(float(c), 4) for c in self.centroid],
            "num_points": int(len(self.points)),
            "view": self.view.name,
            "bbox": None if self.bbox is None else list(self.bbox),
            "alternatives": [a.describe() for a in self.alternatives],
            "backend": self.backend,
            "privileged": self.privileged,
            "notes": list(self.notes),
            "description": self.description,
        }
        if not self.privileged:
            out["label"] = self.label
            return out
        out[PRIVILEGED_KEY] = {
            "label": self.label,
            "alternatives": [a.label for a in self.alternatives],
            "instances": [
                {"label": a.label, "centroid": None if a.centroid is None else [float(v) for v in a.centroid]}
                for a in self.alternatives
            ],
        }
        return out


@dataclass
class Point:
    """A 3-D anchor for a described spot.

    Attributes:
        query: The words that were grounded.
        position: Anchor (3,), base frame.
        pixel: Its projection ``(u, v)`` in ``view``, ``None`` when outside the image.
        view: The camera ``pixel`` refers to.
        on: Label of what the anchor lies on.
        kind: Kind of that thing (see :class:`Instance`).
        description: One line for the pilot.
        backend: Name of the grounding backend.
        privileged: Whether simulator-only information produced it.
        alternatives: Other instances the query matched as well, the chosen one first.
        name: What messages call the thing it lies on (``on`` may be a simulator name).
    """

    query: str
    position: NDArray[np.float64]
    pixel: NDArray[np.float64] | None
    view: Camera
    on: str
    kind: str
    description: str = ""
    backend: str = ""
    privileged: bool = False
    alternatives: list[Instance] = field(default_factory=list)
    name: str = ""

    def summary(self) -> dict:
        """JSON-able facts (for traces and feedback); a privileged backend's ``on`` (a simulator name)
        is under :data:`~waa.perception.grounding.sim_names.PRIVILEGED_KEY`."""
        out = {
            "query": self.query,
            "position": [round(float(c), 4) for c in self.position],
            "pixel": None if self.pixel is None else [round(float(c), 1) for c in self.pixel],
            "view": self.view.name,
            "name": self.name or ("" if self.privileged else self.on),
            "kind": self.kind,
            "backend": self.backend,
            "privileged": self.privileged,
            "description": self.description,
        }
        if self.privileged:
            out[PRIVILEGED_KEY] = {"on": self.on}
        else:
            out["on"] = self.on
        return out
