"""Handlers of the query tools: detect_region, locate_point, propose_grasps.

They read the scene (never move it) and register what they found as references. Their
messages name what was asked and what it was found to be in words (``'black bowl' is the 2nd
of 3 akita black bowls from the left in the NOW view``); a privileged backend's simulator
names stay in the data, under :data:`~waa.perception.grounding.sim_names.PRIVILEGED_KEY`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from waa.harness.text import fmt_vec
from waa.perception.errors import PerceptionError
from waa.perception.grasps.propose import propose_grasps as sample_grasps
from waa.perception.grounding.base import GroundingError, NoMatchError
from waa.perception.grounding.sim_names import PRIVILEGED_KEY
from waa.perception.grounding.types import describe_others
from waa.tools import Feedback

if TYPE_CHECKING:
    from waa.harness.session import Harness


def _view(h: Harness):
    s = h.config.workspace.panel_size
    return h.world.camera("agentview", s, s)


def _within(h: Harness, region_id: str | None):
    if region_id is None:
        return None
    return h.references.get(region_id, "region").payload


def _refused(e: GroundingError, privileged: bool) -> Feedback:
    """A grounding refusal; a privileged backend's no-match lists the scene's names in the data
    (``candidates``: objects, fixtures and parts; ``regions``: goal regions), its message in words."""
    if not (privileged and isinstance(e, NoMatchError) and e.candidates):
        return Feedback.refused(str(e))
    things = [c for c in e.candidates if c not in e.regions]
    return Feedback.refused(str(e), **{PRIVILEGED_KEY: {"candidates": things, "regions": list(e.regions)}})


def detect_region(h: Harness, args) -> Feedback:
    try:
        region = h.grounding.detect_region(h.world, args.query, _view(h), _within(h, args.within_region_id))
    except GroundingError as e:
        return _refused(e, h.grounding.privileged)
    ref = h.references.add("region", region, label=args.query, turn=h.control.turns + 1)
    h.focus_point, h.focus_points = region.centroid, region.points
    box = region.box
    top_z = float(np.percentile(region.points[:, 2], 95))
    others = describe_others(region.alternatives)
    msg = (
        f"{ref.id}: '{args.query}' is {region.words}, {len(region.points)} visible points, centroid "
        f"{fmt_vec(region.centroid)} m, height {box[0, 2]:.3f}..{top_z:.3f} m"
    )
    if others:
        msg += f"; other matches: {others}"
    data = {"region_id": ref.id, **region.summary(), "box": box.tolist(), "top_z": top_z}
    return Feedback(True, msg, data)


def locate_point(h: Harness, args) -> Feedback:
    try:
        point = h.grounding.locate_point(
            h.world, args.query, _view(h), _within(h, args.within_region_id), bool(args.force_refresh)
        )
    except GroundingError as e:
        return _refused(e, h.grounding.privileged)
    ref = h.references.add("point", point, label=args.query, turn=h.control.turns + 1)
    h.focus_point, h.focus_points = point.position, None
    msg = f"{ref.id}: '{args.query}' at {fmt_vec(point.position)} m (on {point.name or point.on})"
    return Feedback(True, msg, {"point_id": ref.id, **point.summary()})


def propose_grasps(h: Harness, args) -> Feedback:
    region = h.references.get(args.region_id, "region").payload
    h.grasp_target = region.label  # the contact target even when no grasp fits (a hook, a push may touch it)
    try:
        seeds = sample_grasps(region)[: h.config.max_grasp_seeds]
    except PerceptionError as e:
        # the sampler names the region by its label (a simulator name for a privileged backend): say its words
        return Feedback.refused(str(e).replace(repr(region.label), region.words))
    if not seeds:
        return Feedback.refused(
            f"no collision-free grasp fits {args.region_id}; try detect_region on a part of it or preview_pose"
        )
    lines, data = [], []
    for s in seeds:
        ref = h.references.add("seed", s, label=s.description, parent=args.region_id, turn=h.control.turns + 1)
        lines.append(f"{ref.id}: {s.description}")
        data.append(
            {
                "seed_id": ref.id,
                "position": [round(float(v), 4) for v in s.position],
                "quaternion_xyzw": [round(float(v), 4) for v in s.quat_xyzw],
                "width_m": round(float(s.width), 4),
                "kind": s.kind,
                "description": s.description,
            }
        )
    h.grasp_target = region.label
    return Feedback(True, f"{len(seeds)} grasp candidates for {args.region_id}: " + "; ".join(lines), {"seeds": data})


QUERY_HANDLERS = {
    "detect_region": detect_region,
    "locate_point": locate_point,
    "propose_grasps": propose_grasps,
}
