"""Collision queries on a :class:`~waa.motion.scene.PlanningScene`.

A :class:`CollisionChecker` answers "is the arm free at ``q``?" for the planner and
"what does it touch, how deep?" for feasibility messages. Two allowances are explicit:

* ``allowed`` labels: the *gripper* (hand, fingers, pads) and a held object may touch
  these objects -- the object being grasped at the end of an approach, or the support
  a held object is put down on. Arm links may not.
* start contacts: with ``CollisionConfig.allow_start_contacts``, a robot-vs-scene
  contact already present in the start configuration may persist as long as it does
  not get deeper than at the start (+1 mm), so a gripper resting on something, or a
  just-grasped object still touching the table, can move away but not push through.
* rest contacts: with ``rest_depth > 0`` (a motion that lowers a held object onto what
  lies below it), a *held object* may press onto a scene object from above -- an
  up-facing surface under it, the contact normal within ~78 deg of the vertical -- up to
  ``rest_depth`` deep, so a bowl can come to rest in a tray instead of hovering a
  clearance above it. The hand, the fingers and the arm never get this allowance,
  and a held object meeting something from the side still collides.
  :meth:`CollisionChecker.resting_on` names what it rests on at a configuration.

Self-collisions of arm links are always collisions; contacts inside the gripper
(finger vs finger, held object vs the fingers holding it) are not.

A :class:`Contact` keeps the simulator's names (body and geom labels); a message names both
sides in words through the scene's :class:`~waa.perception.grounding.sim_names.SceneNames`
(:func:`describe_contacts`), and :meth:`Contact.to_record` is the privileged record of it.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np
from numpy.typing import ArrayLike

from waa.motion.scene import PlanningScene

if TYPE_CHECKING:
    from waa.perception.grounding.sim_names import SceneNames

_DEEPEN_TOL = 1e-3  # m a start contact may deepen before it counts
#: How deep (m) a held object may press onto its support in a lowering motion: a few mm
#: (the position controller then pushes it down onto the surface; the fingers hold it).
REST_DEPTH = 0.004
#: A support faces up: the contact normal's vertical part at least this (within ~78 deg of the
#: vertical: the slanted inner wall of a bowl takes a nested bowl; a wall's side does not).
_REST_NZ = 0.2


@dataclass(frozen=True)
class Contact:
    """One offending contact.

    Attributes:
        robot_part: Robot body name (``robot0_link7``, ``gripper0_leftfinger``) or
            ``held <label>`` for the carried object.
        other: What it touches: a scene label (``table``, ``cube``) or a robot body.
        depth: Penetration (m) beyond the clearance; negative = closer than the clearance.
        self_collision: Both sides belong to the robot (or its held object).
    """

    robot_part: str
    other: str
    depth: float
    self_collision: bool = False

    def describe(self, names: SceneNames) -> str:
        """The contact in words (``the left finger touches the table (0.4 mm deep)``)."""
        what = f"{names.of(self.robot_part)} touches {names.of(self.other)}"
        if self.depth > 0:
            return f"{what} ({self.depth * 1000:.1f} mm deep)"
        return f"{what} (within {-self.depth * 1000:.1f} mm of the clearance)"

    def to_record(self) -> dict[str, Any]:
        """The contact by its simulator names (privileged: for traces and the scripted expert)."""
        return {
            "robot_part": self.robot_part,
            "other": self.other,
            "depth_m": self.depth,
            "self_collision": self.self_collision,
        }


#: How many contacts a message lists (the deepest; the rest are counted).
LISTED = 3


def ranked_contacts(contacts: Iterable[Contact], limit: int = LISTED) -> list[Contact]:
    """The contacts a message lists: one per touching pair (its deepest), deepest first, ``limit`` at most."""
    best: dict[tuple[str, str], Contact] = {}
    for c in contacts:
        key = (c.robot_part, c.other)
        if key not in best or c.depth > best[key].depth:
            best[key] = c
    return sorted(best.values(), key=lambda c: -c.depth)[:limit]


def describe_contacts(contacts: Iterable[Contact], names: SceneNames, limit: int = LISTED) -> str:
    """Summary in words, deepest first, one entry per touching pair (:func:`ranked_contacts`)."""
    contacts = list(contacts)
    pairs = len({(c.robot_part, c.other) for c in contacts})
    text = "; ".join(c.describe(names) for c in ranked_contacts(contacts, limit))
    return text + (f"; and {pairs - limit} more" if pairs > limit else "")


class CollisionChecker:
    """Validity of arm configurations in a planning scene.

    Args:
        scene: The planning copy (its held object is part of the robot).
        allowed: Labels the gripper may touch (a grasp target).
        start_q: Configuration whose existing contacts may persist (see module doc);
            ``None`` allows none.
        rest_depth: How deep (m) a held object may press onto a support below it
            (see module doc); 0 allows no rest contact.
    """

    def __init__(
        self,
        scene: PlanningScene,
        allowed: Iterable[str] = (),
        start_q: ArrayLike | None = None,
        rest_depth: float = 0.0,
    ) -> None:
        if not (np.isfinite(rest_depth) and 0.0 <= rest_depth <= 0.01):
            raise ValueError(f"rest_depth must be in [0, 0.01] m, got {rest_depth!r}")
        self.scene = scene
        self.allowed = frozenset(allowed)
        self.rest_depth = float(rest_depth)
        labels = np.array(scene.labels, dtype=object)
        self._allowed_geom = np.array([lbl in self.allowed for lbl in labels], dtype=bool)
        self._robotish = scene.moving | scene.held_geoms
        self._lo = scene.joint_limits[:, 0] - 1e-9
        self._hi = scene.joint_limits[:, 1] + 1e-9
        self.checks = 0
        self._start: dict[tuple[int, str], float] = {}
        if start_q is not None and scene.config.allow_start_contacts:
            for c, g, _ in self._raw(start_q):
                if not c.self_collision:
                    self._start[(g, c.other)] = min(self._start.get((g, c.other), np.inf), -c.depth)

    @property
    def start_contacts(self) -> list[str]:
        """Labels touched in the start configuration that the plan may keep touching."""
        return sorted({other for _, other in self._start})

    def _part(self, g: int) -> str:
        s = self.scene
        if s.held_geoms[g]:
            return f"held {s.labels[g]}"
        return s.body_names[int(s.model.geom_bodyid[g])]

    def _raw(self, q: ArrayLike) -> list[tuple[Contact, int, float]]:
        """Every filtered contact at ``q`` as (contact, robot geom id, dist); rest contacts
        within ``rest_depth`` are left out (see :meth:`_rests`)."""
        return [(c, g, dist) for c, g, dist, rest in self._all(q) if not (rest and dist >= -self.rest_depth)]

    def _rests(self, i: int, held_geom: int, other: int) -> bool:
        """Whether contact ``i`` of the scene data is a held object (``held_geom``) on top of a
        scene geom: its normal (geom1 -> geom2) points down out of the held object, within
        ~78 deg of the vertical."""
        s = self.scene
        if not s.held_geoms[held_geom] or s.labels[other] == "robot":
            return False
        nz = float(s.data.contact.frame[i, 2])
        down = -nz if int(s.data.contact.geom[i, 0]) == held_geom else nz
        return down >= _REST_NZ

    def _all(self, q: ArrayLike) -> list[tuple[Contact, int, float, bool]]:
        """Every filtered contact at ``q`` as (contact, robot geom id, dist, is a rest contact)."""
        s = self.scene
        s.set_arm(q)
        mujoco.mj_collision(s.model, s.data)
        self.checks += 1
        n = s.data.ncon
        if n == 0:
            return []
        geoms = s.data.contact.geom[:n]
        dists = s.data.contact.dist[:n]
        out = []
        for i, ((g1, g2), dist) in enumerate(zip(geoms, dists, strict=True)):
            r1, r2 = self._robotish[g1], self._robotish[g2]
            if not (r1 or r2):
                continue
            b1, b2 = s.model.geom_bodyid[g1], s.model.geom_bodyid[g2]
            if s.robot[g1] and s.robot[g2] and (s.model.body_parentid[b1] == b2 or s.model.body_parentid[b2] == b1):
                continue  # adjacent links overlap by design (MuJoCo skips these only off the world body)
            if r1 and r2:
                # contacts inside the gripper, and a held object with the hand holding it, are expected
                in_hand = (s.gripper[g1] or s.held_geoms[g1]) and (s.gripper[g2] or s.held_geoms[g2])
                if in_hand:
                    continue
                out.append((Contact(self._part(g1), self._part(g2), -float(dist), True), int(g1), float(dist), False))
                continue
            g, o = (g1, g2) if r1 else (g2, g1)
            if self._allowed_geom[o] and (s.gripper[g] or s.held_geoms[g]):
                continue
            static_robot = s.labels[o] == "robot"
            other = s.body_names[int(s.model.geom_bodyid[o])] if static_robot else s.labels[o]
            rest = self.rest_depth > 0 and self._rests(i, int(g), int(o))
            out.append((Contact(self._part(g), other, -float(dist), static_robot), int(g), float(dist), rest))
        return out

    def resting_on(self, q: ArrayLike) -> list[str]:
        """Labels the held object rests on at ``q`` (allowed rest contacts, see module doc)."""
        if self.rest_depth <= 0:
            return []
        return sorted({c.other for c, _, dist, rest in self._all(q) if rest and dist >= -self.rest_depth})

    def too_deep_rest(self, q: ArrayLike) -> bool:
        """Whether every contact that makes ``q`` invalid is the held object pressing onto a support
        below it deeper than ``rest_depth`` (a lowering went past where the object comes to rest)."""
        if self.rest_depth <= 0:
            return False
        rests = []
        for c, g, dist, rest in self._all(q):
            if (rest and dist >= -self.rest_depth) or self._kept_from_start(g, c.other, dist):
                continue
            rests.append(rest)
        return bool(rests) and all(rests)

    def _kept_from_start(self, g: int, other: str, dist: float) -> bool:
        start = self._start.get((g, other))
        return start is not None and dist >= start - _DEEPEN_TOL

    def contacts(self, q: ArrayLike) -> list[Contact]:
        """Contacts at ``q`` that make it invalid (allowances applied)."""
        bad = []
        for c, g, dist in self._raw(q):
            if not self._kept_from_start(g, c.other, dist):
                bad.append(c)
        return bad

    def __call__(self, q: ArrayLike) -> bool:
        """True when ``q`` is within joint limits and collision-free."""
        qa = np.asarray(q, dtype=np.float64)
        if np.any(qa < self._lo) or np.any(qa > self._hi):
            return False
        s = self.scene
        s.set_arm(qa)
        mujoco.mj_collision(s.model, s.data)
        self.checks += 1
        if s.data.ncon == 0:  # the common case: no pair within the clearance at all
            return True
        return not self.contacts(qa)

    def first_invalid(self, path: ArrayLike, resolution: float) -> tuple[int, list[Contact]] | None:
        """Densely check the polyline ``path`` (N, 7) at ``resolution`` rad (max joint step).

        Returns:
            ``None`` when every interpolated configuration is valid, else the index of
            the segment that fails (0 = the first configuration itself) and the contacts
            found there.
        """
        points, segment = dense_points(path, resolution)
        for q, i in zip(points, segment, strict=True):
            if not self(q):
                return int(i), self.contacts(q)
        return None


def dense_points(path: ArrayLike, resolution: float) -> tuple[np.ndarray, np.ndarray]:
    """Configurations along a polyline no more than ``resolution`` apart in any joint,
    with the index of the segment each belongs to (0 for the start)."""
    pts = np.atleast_2d(np.asarray(path, dtype=np.float64))
    if len(pts) == 1:
        return pts, np.zeros(1, dtype=int)
    steps = np.maximum(1, np.ceil(np.max(np.abs(np.diff(pts, axis=0)), axis=1) / resolution).astype(int))
    seg = np.repeat(np.arange(len(steps)), steps)
    # fraction k / n_i for k = 1..n_i of every segment i
    k = np.arange(len(seg)) - np.repeat(np.cumsum(steps) - steps, steps) + 1
    frac = (k / np.repeat(steps, steps))[:, None]
    inner = pts[seg] + (pts[seg + 1] - pts[seg]) * frac
    return np.concatenate([pts[:1], inner]), np.concatenate([[0], seg + 1])
