"""The groundable things of a simulated scene, read from the MuJoCo model (privileged).

Four kinds:

- ``object``: a movable object (its own free joint), e.g. ``akita_black_bowl_1``;
- ``fixture``: a static or articulated scene fixture, e.g. ``wooden_cabinet_1``, ``table``;
- ``part``: a child body of a fixture, e.g. ``wooden_cabinet_1/top_drawer``, its handle
  ``wooden_cabinet_1/top_drawer_handle`` and ``flat_stove_1/knob``;
- ``site``: a benchmark region (a MuJoCo site), e.g. ``flat_stove_1_cook_region``,
  ``main_table_stove_front_region``, ``wooden_cabinet_1_top_side`` (the cabinet's top).

Each carries the canonical words a query is matched against and the geoms whose pixels
belong to it (sites have none: their points are the scene points inside their box).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

from waa.perception.grounding.query_words import name_words, normalise
from waa.perception.grounding.sim_names import EXTRA_WORDS
from waa.world.sim import SimWorld

#: Child-body suffix of a fixture -> the part's readable name (``None``: not a part of its own).
PART_NAMES: dict[str, str | None] = {
    "cabinet_top": "top drawer",
    "cabinet_middle": "middle drawer",
    "cabinet_bottom": "bottom drawer",
    "button": "knob",
    "burner_plate": "burner",
    "burner": None,  # the stove's base mesh: the stove itself
    "base": None,
}

_SKIP_LABELS = {"robot", "world", "floor"}
_SITE_SUFFIXES = ("_region", "_side")


@dataclass(frozen=True)
class Entity:
    """One groundable thing (see the module docstring).

    Attributes:
        label: Unique name.
        kind: ``object``, ``fixture``, ``part`` or ``site``.
        words: Canonical words of its name (and extra descriptive words).
        keys: Words a query must mention for it to match (goal regions only).
        geoms: Geom ids whose pixels are this thing.
        parent: Label of the object or fixture it belongs to.
        site: MuJoCo site id (sites only, else -1).
    """

    label: str
    kind: str
    words: frozenset[str]
    keys: frozenset[str]
    geoms: frozenset[int]
    parent: str
    site: int = -1

    @property
    def base_name(self) -> str:
        """The label without its instance number (``akita_black_bowl``)."""
        return re.sub(r"_\d+$", "", self.label)


def _extra(label: str) -> set[str]:
    key = re.sub(r"_\d+$", "", label).lower()
    return {normalise(w) for w in EXTRA_WORDS.get(key, "").split()}


def _descendants(model: mujoco.MjModel, body: int) -> set[int]:
    out = {body}
    for b in range(body + 1, model.nbody):
        if int(model.body_parentid[b]) in out:
            out.add(b)
    return out


def _handle_geom(world: SimWorld, body: int, visual: list[int]) -> int | None:
    """The visual geom of a sliding part that sticks out furthest in its opening direction."""
    m, d = world.model, world.data
    joints = [j for j in range(m.njnt) if m.jnt_bodyid[j] == body and m.jnt_type[j] == mujoco.mjtJoint.mjJNT_SLIDE]
    if not joints or len(visual) < 2:
        return None
    j = joints[0]
    lo, hi = m.jnt_range[j]
    opening = d.xaxis[j] * (-1.0 if abs(lo) > abs(hi) else 1.0)
    volumes = [float(np.prod(m.geom_aabb[g, 3:])) for g in visual]
    largest = visual[int(np.argmax(volumes))]
    rest = [g for g in visual if g != largest]
    return max(rest, key=lambda g: float(d.geom_xpos[g] @ opening))


def _parts(world: SimWorld, root_label: str, root_body: int) -> list[Entity]:
    m = world.model
    out = []
    parent_words = name_words(root_label) | _extra(root_label)
    for b in sorted(_descendants(m, root_body) - {root_body}):
        suffix = m.body(b).name.removeprefix(root_label + "_")
        name = PART_NAMES.get(suffix, suffix.replace("_", " "))
        if name is None:
            continue
        geoms = [g for g in range(m.ngeom) if int(m.geom_bodyid[g]) in _descendants(m, b)]
        visual = [g for g in geoms if m.geom_group[g] != 0 and m.geom_rgba[g, 3] > 0]
        if not visual:
            continue
        label = f"{root_label}/{name.replace(' ', '_')}"
        words = frozenset(parent_words | name_words(name))
        out.append(Entity(label, "part", words, frozenset(), frozenset(geoms), root_label))
        handle = _handle_geom(world, b, visual)
        if handle is not None:
            out.append(
                Entity(label + "_handle", "part", words | {"handle"}, frozenset(), frozenset({handle}), root_label)
            )
    return out


def _sites(model: mujoco.MjModel, things: list[Entity]) -> list[Entity]:
    # a region matches only when the query says what sets it apart from the things it is
    # on ("front", "top", "inside" …), so "stove" stays the stove and "rack" the rack
    known = set().union(*(e.words for e in things if e.kind != "part")) if things else set()
    parts = [e for e in things if e.kind == "part" and not e.label.endswith("_handle")]
    out = []
    for s in range(model.nsite):
        name = model.site(s).name
        if not name.endswith(_SITE_SUFFIXES) or name.startswith(("floor", "robot0_", "gripper0_")):
            continue
        words = name_words(name) - {"table", "site"}
        if "contain" in words:
            words |= {"inside"}
        if "side" in words:
            words |= {"surface"}
        words |= {"region", "area"}
        keys = (words - known) | ({"region", "area", "inside"} & words)
        for p in parts:  # "wooden_cabinet_1_top_region" is the inside of the top drawer
            core = name.removesuffix("_region")
            if core.startswith(p.parent + "_") and (name_words(core) - name_words(p.parent)) <= p.words:
                words |= p.words | {"inside"}
                keys = {"inside", "region", "area"}
        parent = next((e.label for e in things if name.startswith(e.label + "_")), "table")
        out.append(Entity(name, "site", frozenset(words), frozenset(keys), frozenset(), parent, s))
    return out


def scene_entities(world: SimWorld) -> list[Entity]:
    """Every object, fixture, fixture part and benchmark region of ``world``'s scene."""
    m = world.model
    free = {world.geom_labels_by_body[int(m.jnt_bodyid[j])] for j in range(m.njnt) if m.jnt_type[j] == 0}
    roots: dict[str, int] = {}
    for b in range(1, m.nbody):
        label = world.geom_labels_by_body[b]
        if int(m.body_rootid[b]) == b and label not in _SKIP_LABELS:
            roots.setdefault(label, b)
    things: list[Entity] = []
    for label, body in sorted(roots.items()):
        geoms = frozenset(g for g in range(m.ngeom) if world.geom_labels[g] == label)
        if not geoms:
            continue
        kind = "object" if label in free else "fixture"
        words = frozenset(name_words(label) | _extra(label))
        things.append(Entity(label, kind, words, frozenset(), geoms, label))
        if kind == "fixture":
            things.extend(_parts(world, label, body))
    return things + _sites(m, things)


def site_box(world: SimWorld, site: int) -> NDArray[np.float64]:
    """Axis-aligned bounds ``[min_xyz, max_xyz]`` (base frame) of a site's box."""
    m, d = world.model, world.data
    half = np.asarray(m.site_size[site], dtype=np.float64)
    if m.site_type[site] != mujoco.mjtGeom.mjGEOM_BOX:
        half = np.array([half[0], half[0], half[1] if m.site_type[site] == mujoco.mjtGeom.mjGEOM_CYLINDER else half[0]])
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)
    corners = world.to_base((signs * half) @ d.site_xmat[site].reshape(3, 3).T + d.site_xpos[site])
    return np.stack([corners.min(axis=0), corners.max(axis=0)])
