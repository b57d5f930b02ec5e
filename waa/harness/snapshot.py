"""A harness session's state at the start of a turn, saved beside the simulator state for branching.

The simulator state (``World.get_state``) restores the physical scene; this restores what the
pilot could refer to and what shapes the next Canvas: the references registry (regions, points,
grasp seeds — and the pending action as a recipe, re-planned on restore because a plan belongs
to a live planner), the Contact-view memory (the stability term of eq. 2), the focus the views
centre on, the last drag's arrow and the skill state of the control context.

It is data, never code: a JSON document (``states/turn_N.session.json``) plus its bulky arrays
(``states/turn_N.session.npz``, read with ``allow_pickle=False``). Every field is checked on
reading — its type, each array's dtype and shape, every number finite — so a crafted snapshot is
refused with the field that is wrong, and builds nothing but the data types named below.

Document, version 1 (``"format": "waa-session"``; ``{"$array": KEY}`` names an array of the ``.npz``)::

    references    {"epoch": int, "next": int, "records": [record]}
      record      {id, kind, label, epoch, parent, turn, status, status_note, payload}
      payload     region: {query, label, kind, points: $array (N,3), centroid: [3], view: camera,
                           mask: $array (H,W) bool, bbox: [4] | null, context: $array (M,3),
                           alternatives: [instance], description, backend, privileged, notes: [str]}
                  point:  {query, position: [3], pixel: [2] | null, view: camera, on, kind,
                           description, backend, privileged, alternatives: [instance]}
                  seed:   {position, approach, closing: [3], quat_xyzw: [4], width, depth, kind,
                           yaw_deg, clearance, score, region, description}
                  action: {position: [3], quat_xyzw: [4], approach_distance, allowed_contacts: [str]}
      instance    {label, kind, centroid: [3] | null, visible_points: int, score, name, ordinal: int, alike}
      (``name`` / ``ordinal`` / ``alike``: what messages call it; optional, ``""`` / 0 when absent)
      camera      {name, width, height, K: 3x3, T_base_cam: 4x4}
    focus_point   [3] | null;  focus_points: $array (N,3) | null;  grasp_target: str | null
    previous_views {front: camera, side: camera, score, terms: {str: number}} | null
    last_arrow    {start: [3], end: [3], label} | null
    skill         {name: value} for each of ``waa.workspace.control.SKILL_STATE``
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from waa.perception.grasps.types import GraspSeed
from waa.perception.grounding.types import Instance, Point, Region
from waa.workspace.contact_views import ContactViews
from waa.workspace.control import SKILL_STATE
from waa.workspace.overlays import DragArrow
from waa.workspace.references import KIND_INFO, Reference
from waa.world.camera import Camera

FORMAT = "waa-session"
VERSION = 1
_STATUSES = ("valid", "expired", "discarded", "superseded", "executed")


class SessionSnapshotError(ValueError):
    """A session snapshot that cannot be read: the message names the field and what is wrong with it."""


@dataclass
class ActionRecipe:
    """What re-creates a pending action on the restored state (its plan is made again)."""

    position: np.ndarray
    quat_xyzw: np.ndarray
    approach_distance: float
    allowed_contacts: tuple[str, ...]


@dataclass
class SessionState:
    """A decoded snapshot: plain data, applied to a live harness by :func:`restore_session`."""

    epoch: int
    next_id: int
    references: list[Reference]
    focus_point: np.ndarray | None
    focus_points: np.ndarray | None
    grasp_target: str | None
    previous_views: ContactViews | None
    last_arrow: DragArrow | None
    skill: dict[str, Any]


# ---------------------------------------------------------------------------------------------- writing
class _Writer:
    def __init__(self) -> None:
        self.arrays: dict[str, np.ndarray] = {}

    def array(self, key: str, a: np.ndarray) -> dict[str, str]:
        self.arrays[key] = np.ascontiguousarray(a)
        return {"$array": key}

    def vec(self, v: Any) -> list[float] | None:
        return None if v is None else [float(x) for x in np.asarray(v, dtype=np.float64).ravel()]


def _camera(c: Camera) -> dict[str, Any]:
    return {
        "name": c.name,
        "width": int(c.width),
        "height": int(c.height),
        "K": c.K.tolist(),
        "T_base_cam": c.T_base_cam.tolist(),
    }


def _instance(w: _Writer, a: Instance) -> dict[str, Any]:
    return {"label": a.label, "kind": a.kind, "centroid": w.vec(a.centroid), "visible_points": int(a.visible_points),
            "score": float(a.score), "name": a.name, "ordinal": int(a.ordinal), "alike": a.alike}  # fmt: skip


def _payload(w: _Writer, ref: Reference) -> dict[str, Any]:
    p, key = ref.payload, f"ref/{ref.id}"
    if ref.kind == "region":
        return {
            "query": p.query, "label": p.label, "kind": p.kind, "points": w.array(f"{key}/points", p.points),
            "centroid": w.vec(p.centroid), "view": _camera(p.view), "mask": w.array(f"{key}/mask", p.mask),
            "bbox": None if p.bbox is None else [int(v) for v in p.bbox],
            "context": w.array(f"{key}/context", p.context), "alternatives": [_instance(w, a) for a in p.alternatives],
            "description": p.description, "backend": p.backend, "privileged": bool(p.privileged),
            "notes": list(p.notes), "name": p.name,
        }  # fmt: skip
    if ref.kind == "point":
        return {
            "query": p.query, "position": w.vec(p.position), "pixel": w.vec(p.pixel), "view": _camera(p.view),
            "on": p.on, "kind": p.kind, "description": p.description, "backend": p.backend,
            "privileged": bool(p.privileged), "alternatives": [_instance(w, a) for a in p.alternatives],
            "name": p.name,
        }  # fmt: skip
    if ref.kind == "seed":
        return {
            "position": w.vec(p.position), "quat_xyzw": w.vec(p.quat_xyzw), "approach": w.vec(p.approach),
            "closing": w.vec(p.closing), "width": float(p.width), "depth": float(p.depth), "kind": p.kind,
            "yaw_deg": float(p.yaw_deg), "clearance": float(p.clearance), "score": float(p.score),
            "region": p.region, "description": p.description,
        }  # fmt: skip
    return {
        "position": w.vec(p.position),
        "quat_xyzw": w.vec(p.quat_xyzw),
        "approach_distance": float(p.approach_distance),
        "allowed_contacts": [str(c) for c in p.allowed_contacts],
    }


def save_session(h: Any) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """The session state of harness ``h`` as ``(document, arrays)`` (see the module docstring)."""
    w = _Writer()
    records = []
    for ref in h.references.records():
        records.append({**ref.summary(), "payload": _payload(w, ref)})
    views = h.workspace.previous_views
    arrow = h.last_arrow
    doc = {
        "format": FORMAT,
        "version": VERSION,
        "references": {"epoch": int(h.references.epoch), "next": int(h.references.next_id), "records": records},
        "focus_point": w.vec(h.focus_point),
        "focus_points": None if h.focus_points is None else w.array("focus_points", h.focus_points),
        "grasp_target": h.grasp_target,
        "previous_views": None
        if views is None
        else {
            "front": _camera(views.front),
            "side": _camera(views.side),
            "score": float(views.score),
            "terms": {str(k): float(v) for k, v in views.terms.items()},
        },  # fmt: skip
        "last_arrow": None
        if arrow is None
        else {"start": w.vec(arrow.start), "end": w.vec(arrow.end), "label": arrow.label},
        # the skill text and guidance the pilot was shown
        "skill": {k: _jsonable_skill(getattr(h.control, k, None)) for k in SKILL_STATE},
    }
    return doc, w.arrays


def _jsonable_skill(v: Any) -> Any:
    return list(v) if isinstance(v, tuple) else v


# ---------------------------------------------------------------------------------------------- reading
class _Reader:
    """Typed access to a decoded document; every refusal names the field."""

    def __init__(self, arrays: dict[str, np.ndarray]) -> None:
        self.arrays = arrays

    @staticmethod
    def fail(where: str, what: str) -> SessionSnapshotError:
        return SessionSnapshotError(f"{where}: {what}")

    def obj(self, v: Any, where: str) -> dict[str, Any]:
        if not isinstance(v, dict):
            raise self.fail(where, f"must be an object, got {type(v).__name__}")
        return v

    def get(self, d: dict[str, Any], key: str, where: str) -> Any:
        if key not in d:
            raise self.fail(f"{where}.{key}", "is missing")
        return d[key]

    def str(self, d: dict[str, Any], key: str, where: str, optional: bool = False) -> str | None:
        v = d.get(key) if optional else self.get(d, key, where)
        if v is None and optional:
            return None
        if not isinstance(v, str):
            raise self.fail(f"{where}.{key}", f"must be a string, got {type(v).__name__}")
        return v

    def words(self, d: dict[str, Any], key: str, where: str) -> str:
        """An optional text field (what messages call a thing; ``""`` when a snapshot predates it)."""
        return self.str(d, key, where, optional=True) or ""

    def int(self, d: dict[str, Any], key: str, where: str, optional: bool = False, low: int = 0) -> int | None:
        v = d.get(key) if optional else self.get(d, key, where)
        if v is None and optional:
            return None
        if isinstance(v, bool) or not isinstance(v, int) or v < low:
            raise self.fail(f"{where}.{key}", f"must be an integer >= {low}, got {v!r}")
        return v

    def float(self, d: dict[str, Any], key: str, where: str) -> float:
        v = self.get(d, key, where)
        if isinstance(v, bool) or not isinstance(v, int | float) or not np.isfinite(v):
            raise self.fail(f"{where}.{key}", f"must be a finite number, got {v!r}")
        return float(v)

    def bool(self, d: dict[str, Any], key: str, where: str) -> bool:
        v = self.get(d, key, where)
        if not isinstance(v, bool):
            raise self.fail(f"{where}.{key}", f"must be true or false, got {v!r}")
        return v

    def strs(self, d: dict[str, Any], key: str, where: str) -> list[str]:
        v = self.get(d, key, where)
        if not isinstance(v, list) or not all(isinstance(s, str) for s in v):
            raise self.fail(f"{where}.{key}", "must be a list of strings")
        return v

    def vec(self, d: dict[str, Any], key: str, where: str, n: int, optional: bool = False) -> np.ndarray | None:
        v = d.get(key) if optional else self.get(d, key, where)
        if v is None and optional:
            return None
        return self.numbers(v, f"{where}.{key}", (n,))

    def numbers(self, v: Any, where: str, shape: tuple[int, ...]) -> np.ndarray:
        try:
            a = np.asarray(v, dtype=np.float64)
        except (TypeError, ValueError):
            raise self.fail(where, f"must be numbers of shape {shape}") from None
        if a.shape != shape or isinstance(v, str | bytes):
            raise self.fail(where, f"must have shape {shape}, got {a.shape}")
        if not np.isfinite(a).all():
            raise self.fail(where, "holds a number that is not finite")
        return a

    def array(self, d: dict[str, Any], key: str, where: str, kind: str, cols: int | None) -> np.ndarray:
        """The ``.npz`` array named by ``d[key]``: dtype kind ``kind`` (``f`` or ``b``), 2-D, ``cols`` wide."""
        ref = self.obj(self.get(d, key, where), f"{where}.{key}")
        name = ref.get("$array")
        if not isinstance(name, str) or name not in self.arrays:
            raise self.fail(f"{where}.{key}", f"names array {name!r}, which the .npz file does not hold")
        a = self.arrays[name]
        if a.dtype.kind != kind or a.ndim != 2 or (cols is not None and a.shape[1] != cols):
            want = f"{'float' if kind == 'f' else 'bool'} (N, {cols if cols is not None else 'W'})"
            raise self.fail(f"{where}.{key}", f"array {name!r} must be {want}, got {a.dtype} {a.shape}")
        if kind == "f":
            if not np.isfinite(a).all():
                raise self.fail(f"{where}.{key}", f"array {name!r} holds numbers that are not finite")
            return a.astype(np.float64, copy=False)
        return a

    def camera(self, v: Any, where: str) -> Camera:
        d = self.obj(v, where)
        try:
            return Camera(
                self.str(d, "name", where),
                self.int(d, "width", where, low=1),
                self.int(d, "height", where, low=1),
                self.numbers(self.get(d, "K", where), f"{where}.K", (3, 3)),
                self.numbers(self.get(d, "T_base_cam", where), f"{where}.T_base_cam", (4, 4)),
            )
        except SessionSnapshotError:
            raise
        except ValueError as e:  # Camera's own checks (a proper rotation)
            raise self.fail(where, str(e)) from None

    def instances(self, d: dict[str, Any], where: str) -> list[Instance]:
        v = self.get(d, "alternatives", where)
        if not isinstance(v, list):
            raise self.fail(f"{where}.alternatives", "must be a list")
        out = []
        for i, a in enumerate(v):
            w = f"{where}.alternatives[{i}]"
            a = self.obj(a, w)
            out.append(Instance(self.str(a, "label", w), self.str(a, "kind", w), self.vec(a, "centroid", w, 3, True),
                                self.int(a, "visible_points", w), self.float(a, "score", w), self.words(a, "name", w),
                                self.int(a, "ordinal", w, True) or 0, self.words(a, "alike", w)))  # fmt: skip
        return out


def _region(r: _Reader, d: dict[str, Any], w: str) -> Region:
    view = r.camera(r.get(d, "view", w), f"{w}.view")
    mask = r.array(d, "mask", w, "b", view.width)
    if mask.shape[0] != view.height:
        raise r.fail(f"{w}.mask", f"must be {view.height}x{view.width} (its view), got {mask.shape}")
    bbox = d.get("bbox")
    if bbox is not None:
        bbox = tuple(int(v) for v in r.numbers(bbox, f"{w}.bbox", (4,)))
    return Region(
        r.str(d, "query", w), r.str(d, "label", w), r.str(d, "kind", w), r.array(d, "points", w, "f", 3),
        r.vec(d, "centroid", w, 3), view, mask, bbox, r.array(d, "context", w, "f", 3), r.instances(d, w),
        r.str(d, "description", w), r.str(d, "backend", w), r.bool(d, "privileged", w), r.strs(d, "notes", w),
        r.words(d, "name", w),
    )  # fmt: skip


def _point(r: _Reader, d: dict[str, Any], w: str) -> Point:
    return Point(
        r.str(d, "query", w), r.vec(d, "position", w, 3), r.vec(d, "pixel", w, 2, True),
        r.camera(r.get(d, "view", w), f"{w}.view"), r.str(d, "on", w), r.str(d, "kind", w),
        r.str(d, "description", w), r.str(d, "backend", w), r.bool(d, "privileged", w), r.instances(d, w),
        r.words(d, "name", w),
    )  # fmt: skip


def _seed(r: _Reader, d: dict[str, Any], w: str) -> GraspSeed:
    return GraspSeed(
        r.vec(d, "position", w, 3), r.vec(d, "quat_xyzw", w, 4), r.vec(d, "approach", w, 3),
        r.vec(d, "closing", w, 3), r.float(d, "width", w), r.float(d, "depth", w), r.str(d, "kind", w),
        r.float(d, "yaw_deg", w), r.float(d, "clearance", w), r.float(d, "score", w), r.str(d, "region", w),
        r.str(d, "description", w),
    )  # fmt: skip


def _recipe(r: _Reader, d: dict[str, Any], w: str) -> ActionRecipe:
    q = r.vec(d, "quat_xyzw", w, 4)
    if not 0.5 < float(np.linalg.norm(q)) < 2.0:
        raise r.fail(f"{w}.quat_xyzw", "is not a (near) unit quaternion")
    return ActionRecipe(r.vec(d, "position", w, 3), q, r.float(d, "approach_distance", w),
                        tuple(r.strs(d, "allowed_contacts", w)))  # fmt: skip


_PAYLOADS = {"region": _region, "point": _point, "seed": _seed, "action": _recipe}


def _reference(r: _Reader, v: Any, w: str) -> Reference:
    d = r.obj(v, w)
    kind = r.str(d, "kind", w)
    if kind not in KIND_INFO:
        raise r.fail(f"{w}.kind", f"must be one of {sorted(KIND_INFO)}, got {kind!r}")
    rid = r.str(d, "id", w)
    if not rid.startswith(kind + "_") or not rid[len(kind) + 1 :].isdigit():
        raise r.fail(f"{w}.id", f"must look like {kind}_<n>, got {rid!r}")
    status = r.str(d, "status", w)
    if status not in _STATUSES:
        raise r.fail(f"{w}.status", f"must be one of {_STATUSES}, got {status!r}")
    payload = _PAYLOADS[kind](r, r.obj(r.get(d, "payload", w), f"{w}.payload"), f"{w}.payload")
    return Reference(rid, kind, payload, r.str(d, "label", w), r.int(d, "epoch", w), r.str(d, "parent", w, True),
                     r.int(d, "turn", w, True), status, r.str(d, "status_note", w))  # fmt: skip


def _scalar(x: Any) -> bool:
    if x is None or isinstance(x, str):
        return True
    return isinstance(x, int | float) and not isinstance(x, bool) and bool(np.isfinite(x))


def _skill_value(x: Any) -> bool:
    """Whether ``x`` is a value a skill field may hold: null, a string, a finite number, or a list of those."""
    return _scalar(x) or (isinstance(x, list) and all(_scalar(v) for v in x))


def _skill(r: _Reader, v: Any) -> dict[str, Any]:
    d = r.obj(v, "skill")
    out: dict[str, Any] = {}
    for k in SKILL_STATE:
        x = d.get(k)
        if not _skill_value(x):
            raise r.fail(f"skill.{k}", f"must be null, a string, a finite number or a list of them, got {x!r:.80}")
        out[k] = tuple(x) if isinstance(x, list) else x  # tuples and lists travel as JSON lists
    return out


def decode_session(doc: Any, arrays: dict[str, np.ndarray]) -> SessionState:
    """Check and decode a snapshot document and its arrays.

    Raises:
        SessionSnapshotError: Naming the field that is missing, of the wrong type or shape, or not finite.
    """
    r = _Reader(arrays)
    d = r.obj(doc, "session")
    if d.get("format") != FORMAT:
        raise r.fail("format", f"is not a {FORMAT} document (got {d.get('format')!r})")
    if d.get("version") != VERSION:
        raise r.fail("version", f"this waa reads version {VERSION}, got {d.get('version')!r}")
    refs = r.obj(r.get(d, "references", "session"), "references")
    records = r.get(refs, "records", "references")
    if not isinstance(records, list):
        raise r.fail("references.records", "must be a list")
    decoded = [_reference(r, v, f"references.records[{i}]") for i, v in enumerate(records)]
    if len({x.id for x in decoded}) != len(decoded):
        raise r.fail("references.records", "holds the same id twice")
    next_id = r.int(refs, "next", "references", low=1)
    if decoded and next_id <= max(int(x.id.rsplit("_", 1)[1]) for x in decoded):
        raise r.fail("references.next", f"must be above every record's number, got {next_id}")
    fp = d.get("focus_points")
    views = d.get("previous_views")
    if views is not None:
        v = r.obj(views, "previous_views")
        terms = r.obj(r.get(v, "terms", "previous_views"), "previous_views.terms")
        views = ContactViews(
            r.camera(r.get(v, "front", "previous_views"), "previous_views.front"),
            r.camera(r.get(v, "side", "previous_views"), "previous_views.side"),
            r.float(v, "score", "previous_views"),
            {str(k): r.float(terms, k, "previous_views.terms") for k in terms},
        )
    arrow = d.get("last_arrow")
    if arrow is not None:
        a = r.obj(arrow, "last_arrow")
        arrow = DragArrow(tuple(r.vec(a, "start", "last_arrow", 3)), tuple(r.vec(a, "end", "last_arrow", 3)),
                          r.str(a, "label", "last_arrow"))  # fmt: skip
    return SessionState(
        epoch=r.int(refs, "epoch", "references"),
        next_id=next_id,
        references=decoded,
        focus_point=r.vec(d, "focus_point", "session", 3, True),
        focus_points=None if fp is None else r.array(d, "focus_points", "session", "f", 3),
        grasp_target=r.str(d, "grasp_target", "session", True),
        previous_views=views,
        last_arrow=arrow,
        skill=_skill(r, d.get("skill", {})),
    )


def restore_session(h: Any, state: SessionState) -> None:
    """Put a decoded session into harness ``h`` (its world already restored to the same turn).

    Pending actions are planned again from their recipes on the restored state.
    """
    for ref in state.references:
        if ref.kind == "action" and isinstance(ref.payload, ActionRecipe):
            r = ref.payload
            ref.payload = h.motion.propose(r.position, r.quat_xyzw, r.approach_distance, r.allowed_contacts)
    h.references.restore(state.epoch, state.next_id, state.references)
    h.control.references = h.references
    h.focus_point, h.focus_points = state.focus_point, state.focus_points
    h.grasp_target = state.grasp_target
    h.workspace.previous_views = state.previous_views
    h.last_arrow = state.last_arrow
    for k, v in state.skill.items():
        setattr(h.control, k, v)
