"""The ``sim`` grounding backend: queries resolved against the simulator's own names.

Privileged: it reads object names, geoms and segmentation through
``world.privileged("grounding: sim")``, so every trace records that it was used.

``detect_region`` matches the query's words to the scene's objects, fixture parts and
goal regions (:mod:`waa.perception.grounding.sim_entities`), segments the best match in the given
view by geom id and lifts its pixels with the view's rendered depth. A few extra
viewpoints around the match (configurable) complete its far side, so grasps can be
sampled from its shape; the scene points around it come along as collision context.
``locate_point`` turns the match into one anchor: the top surface at the centre of an
object or region, the centroid of a part such as a handle or knob.

Messages name things in words, look-alikes by their number from the left in the NOW view
(:mod:`waa.perception.grounding.sim_names`), and a query may name a look-alike the same way ("the 2nd
akita black bowl"). The labels stay in the regions' and points' privileged fields.
"""

from __future__ import annotations

import re
from collections import OrderedDict
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from waa.perception.grounding.base import (
    GroundingBackend,
    GroundingError,
    NoMatchError,
    NotVisibleError,
    register_grounding,
)
from waa.perception.grounding.query_words import ParsedQuery, match_score, parse_query
from waa.perception.grounding.sim_entities import Entity, scene_entities
from waa.perception.grounding.sim_names import SceneNames, base_name, ordinal, plural, split_ordinal, thing_words
from waa.perception.grounding.sim_queries import (
    check_query,
    describe_region,
    explicit_labels,
    fmt,
    inside_text,
    no_match_message,
)
from waa.perception.grounding.sim_views import SceneView, aim_point, entity_points, gather, render_view, top_centre
from waa.perception.grounding.types import Instance, Point, Region
from waa.world.camera import Camera
from waa.world.pointcloud import ring_cameras

if TYPE_CHECKING:
    from waa.world.base import World
    from waa.world.privileged import SimOracle

PURPOSE = "grounding: sim"
#: Words that say where on a thing, not what: "the centre" within a region means its centre.
_SPOT_WORDS = frozenset({"center", "top", "point", "spot", "middle", "here", "surface"})
_CENTRE = re.compile(r"^\s*(?:the\s+)?(?:cent(?:er|re)|middle)\s+(?:point\s+)?of\s+")


@dataclass(frozen=True)
class SimGroundingConfig:
    """Settings of the ``sim`` backend.

    Attributes:
        extra_views: Viewpoints around the match fused with the given view (0: the view alone).
        extra_size: Square image size of those viewpoints (px).
        extra_radius: Their distance from the match (m).
        extra_elevation_deg: Their elevation above the horizontal.
        extra_fovy_deg: Their vertical field of view.
        context_radius: Scene points this far around the region's box become its
            collision context (m).
        voxel: Voxel edge thinning fused points (m).
        within_margin: Margin around an earlier region's box for ``within`` (m).
        anchor_radius: Horizontal radius around an object's centre whose highest point is
            its ``locate_point`` anchor (m).
        cache_size: ``locate_point`` answers kept for reuse.
    """

    extra_views: int = 4
    extra_size: int = 160
    extra_radius: float = 0.55
    extra_elevation_deg: float = 55.0
    extra_fovy_deg: float = 50.0
    context_radius: float = 0.12
    voxel: float = 0.003
    within_margin: float = 0.01
    anchor_radius: float = 0.015
    cache_size: int = 32

    def __post_init__(self) -> None:
        if self.extra_views < 0 or self.cache_size < 0:
            raise ValueError("extra_views and cache_size must be >= 0")
        if self.extra_size < 16:
            raise ValueError(f"extra_size must be >= 16 px, got {self.extra_size}")
        positive = ("extra_radius", "context_radius", "voxel", "anchor_radius", "extra_fovy_deg")
        for name in positive:
            if getattr(self, name) <= 0:
                raise ValueError(f"{name} must be positive, got {getattr(self, name)}")
        if self.within_margin < 0:
            raise ValueError(f"within_margin must be >= 0, got {self.within_margin}")


@dataclass
class _Ranked:
    entity: Entity
    score: float  # match score with its tie-break (see match_score)
    ratio: float  # share of the query's words matched
    points: NDArray[np.float64]  # visible in the given view (after ``within``)


@register_grounding
class SimGrounding(GroundingBackend):
    """Privileged grounding from simulator names and segmentation (module docstring)."""

    name = "sim"
    config_class = SimGroundingConfig
    privileged = True

    def __init__(self, config: SimGroundingConfig | None = None) -> None:
        super().__init__(config)
        self._entities: tuple[tuple[int, str], list[Entity], SceneNames] | None = None
        self._cache: OrderedDict[tuple, Point] = OrderedDict()

    def reset(self) -> None:
        self._entities = None
        self._cache.clear()

    # ------------------------------------------------------------------ public
    def entities(self, world: World) -> list[Entity]:
        """The groundable things of ``world``'s scene (cached per task)."""
        oracle = self._oracle(world)
        w = oracle.world
        key = (id(w.model), w.task.name)
        if self._entities is None or self._entities[0] != key:
            self._entities = (key, scene_entities(w), SceneNames(w.model, w.geom_labels_by_body))
        return self._entities[1]

    def names(self, world: World) -> SceneNames:
        """The scene's phrases, look-alikes numbered as they stand now."""
        self.entities(world)
        assert self._entities is not None
        names = self._entities[2]
        names.refresh(self._oracle(world).world.data)
        return names

    def phrase(self, world: World, entity: Entity, numbered: bool = True, names: SceneNames | None = None) -> str:
        """What messages call ``entity`` (``the top drawer's handle of the wooden cabinet``); with
        ``numbered=False`` look-alikes are not told apart (``the akita black bowl``). ``names``: the
        scene's phrases just refreshed (else they are refreshed now)."""
        names = names or self.names(world)
        if entity.kind == "site":
            parts = [e.label for e in self.entities(world) if e.kind == "part"]
            return names.site(entity.label, entity.parent, parts, numbered)
        return names.of(entity.label, numbered)

    def detect_region(self, world: World, query: str, view: Camera, within: Region | None = None) -> Region:
        words, nth = split_ordinal(query) if isinstance(query, str) else (query, None)
        parsed = check_query(words)
        oracle = self._oracle(world)
        entities = self.entities(world)
        names = self.names(world)
        main = render_view(oracle, view)
        ranked = self._rank(parsed, entities, main, within, world)
        if nth is not None:
            ranked = self._nth(ranked, nth, names, query)
        best = ranked[0]
        alternatives = self._alternatives(best, ranked, entities, main, within, world)
        pts, context, mask = self._gather(oracle, best.entity, main, within)
        if len(pts) == 0:
            others = [a.name for a in alternatives if a.label != best.entity.label]
            raise NotVisibleError(
                f"{alternatives[0].name} matches {query!r} but none of it is visible "
                f"(from {_view_words(view)} or around it){inside_text(within)}; it may be hidden inside or behind "
                "something" + (f"; other matches: {', '.join(others)}" if others else "")
            )
        rows, cols = np.nonzero(mask)
        bbox = None if len(rows) == 0 else (int(cols.min()), int(rows.min()), int(cols.max()) + 1, int(rows.max()) + 1)
        notes = []
        if parsed.qualifier:
            notes.append(
                f"the qualifier {parsed.qualifier!r} was not used: choose among the instances listed "
                "(with their centroids) yourself"
            )
        region = Region(
            query=query,
            label=best.entity.label,
            kind=best.entity.kind,
            points=pts,
            centroid=pts.mean(axis=0),
            view=view,
            mask=mask,
            bbox=bbox,
            context=context,
            alternatives=alternatives,
            backend=self.name,
            privileged=self.privileged,
            notes=notes,
            name=alternatives[0].name,
        )
        region.description = describe_region(region)
        return region

    def locate_point(
        self,
        world: World,
        query: str,
        view: Camera,
        within: Region | None = None,
        force_refresh: bool = False,
    ) -> Point:
        check_query(query)
        oracle = self._oracle(world)
        w = oracle.world
        key = (
            id(w),
            query.strip().lower(),
            view.name,
            view.T_base_cam.tobytes(),
            None if within is None else (within.label, within.centroid.tobytes()),
            round(w.sim_time, 6),
            w.data.qpos.tobytes(),
        )
        if not force_refresh and key in self._cache:
            return self._cache[key]
        target = _CENTRE.sub("", query)
        if within is not None and parse_query(target).words <= _SPOT_WORDS:
            target = within.label  # "the centre" inside a region: the region's own thing
        region = self.detect_region(world, target, view, within)
        entity = next(e for e in self.entities(world) if e.label == region.label)
        if entity.kind == "part":
            anchor, what = region.centroid, "centroid"
        else:
            anchor, what = top_centre(region.points, self.config.anchor_radius), "top centre"
        uv, z = view.project(anchor)
        pixel = uv if z > 0 and bool(view.in_image(uv)[0]) else None
        seen = f"pixel ({pixel[0]:.0f}, {pixel[1]:.0f}) in {_view_words(view)}" if pixel is not None else ""
        where = seen or "outside the view"
        point = Point(
            query=query,
            position=np.asarray(anchor, dtype=np.float64),
            pixel=pixel,
            view=view,
            on=region.label,
            kind=region.kind,
            description=f"{what} of {region.words}: [{fmt(anchor)}] m, {where}",
            backend=self.name,
            privileged=self.privileged,
            alternatives=region.alternatives,
            name=region.words,
        )
        if self.config.cache_size:
            self._cache[key] = point
            while len(self._cache) > self.config.cache_size:
                self._cache.popitem(last=False)
        return point

    # ------------------------------------------------------------------ internals
    def _oracle(self, world: World) -> SimOracle:
        if not hasattr(world, "privileged") or not hasattr(world, "geom_labels"):
            raise GroundingError(
                f"the 'sim' grounding backend needs a simulated world, got {type(world).__name__}; "
                "use a non-privileged backend on a real robot"
            )
        return world.privileged(PURPOSE)  # type: ignore[attr-defined]

    def _rank(
        self, parsed: ParsedQuery, entities: list[Entity], main: SceneView, within: Region | None, world: World
    ) -> list[_Ranked]:
        explicit = explicit_labels(parsed.text, entities)
        scored = (
            [(e, 1.0) for e in explicit]
            if explicit
            else [(e, s) for e in entities if (s := match_score(parsed.words, e.words, e.keys)) > 0]
        )
        if not scored:
            names = self.names(world)
            things = [self.phrase(world, e, False, names) for e in entities if e.kind != "site"]
            sites = [self.phrase(world, e, False, names) for e in entities if e.kind == "site"]
            raise NoMatchError(
                no_match_message(parsed, things, sites),
                [e.label for e in entities],
                [e.label for e in entities if e.kind == "site"],
            )
        n = max(len(parsed.words), 1)
        ranked = [
            _Ranked(
                e,
                s,
                1.0 if explicit else len(parsed.words & e.words) / n,
                self._restrict(entity_points(main, e), within),
            )
            for e, s in scored
        ]
        if within is not None:  # only what lies inside the earlier region can be meant
            ranked = [r for r in ranked if len(r.points)]
            if not ranked:
                raise NotVisibleError(
                    f"nothing matching {parsed.text!r} is visible{inside_text(within)}; "
                    "detect it without within_region_id or check the region"
                )
        # best word match first; among equals the plainest name, then the most visible
        ranked.sort(key=lambda r: (-r.ratio, -r.score, len(r.points) == 0, -len(r.points), r.entity.label))
        return ranked

    def _nth(self, ranked: list[_Ranked], nth: int, names: SceneNames, query: str) -> list[_Ranked]:
        """``ranked`` with the ``nth`` look-alike of the best match first: the query numbered it (the
        number counts the things of one name, or the fixtures of one name a part belongs to, from the
        left in the NOW view)."""
        best = ranked[0].entity
        owner = best.label if best.kind in ("object", "fixture") else best.parent
        group = names.groups.get(base_name(owner), [])
        if not group:
            if nth == 1:
                return ranked
            raise GroundingError(
                f"{query!r} asks for the {ordinal(nth)} one, but there is only one {thing_words(owner)}; "
                "ask for it without a number"
            )
        chosen = names.lookalike(base_name(owner), nth)
        if chosen is None:
            raise GroundingError(
                f"{query!r} asks for the {ordinal(nth)} one, but there are {len(group)} "
                f"{plural(thing_words(owner))}: number them 1 to {len(group)} from the left in the NOW view"
            )
        label = chosen + best.label[len(owner) :]
        first = [r for r in ranked if r.entity.label == label]
        if not first:
            raise NotVisibleError(f"the {ordinal(nth)} {thing_words(owner)} does not match {query!r} here")
        return first + [r for r in ranked if r.entity.label != label]

    def _alternatives(
        self,
        best: _Ranked,
        ranked: list[_Ranked],
        entities: list[Entity],
        main: SceneView,
        within: Region | None,
        world: World,
    ) -> list[Instance]:
        chosen = [r for r in ranked if r.ratio == best.ratio]
        labels = {r.entity.label for r in chosen}
        for e in entities:  # every instance of the same kind of thing, matched or not
            if e.base_name == best.entity.base_name and e.label not in labels and e.kind == best.entity.kind:
                chosen.append(_Ranked(e, 0.0, 0.0, self._restrict(entity_points(main, e), within)))
                labels.add(e.label)
        names = self.names(world)
        out = []
        for r in chosen:
            owner = r.entity.label if r.entity.kind in ("object", "fixture") else r.entity.parent
            at = names.numbered(owner) if r.entity.kind != "site" else None
            out.append(
                Instance(
                    r.entity.label,
                    r.entity.kind,
                    r.points.mean(axis=0) if len(r.points) else None,
                    len(r.points),
                    r.ratio,
                    name=self.phrase(world, r.entity, names=names),
                    ordinal=at[0] if at else 0,
                    alike=self._alike(r.entity, owner) if at else "",
                )
            )
        return out

    @staticmethod
    def _alike(entity: Entity, owner: str) -> str:
        """The look-alikes ``entity`` is numbered among, in words: ``akita black bowls``; for a part,
        the same part of each (``top drawers of the wooden cabinets``)."""
        things = plural(thing_words(owner))
        if entity.label == owner:
            return things
        part = entity.label.split("/", 1)[1].replace("_", " ")
        return f"{plural(part)} of the {things}"

    def _restrict(self, points: NDArray[np.float64], within: Region | None) -> NDArray[np.float64]:
        if within is None or len(points) == 0:
            return points
        return points[within.contains(points, self.config.within_margin)]

    def _gather(
        self, oracle: SimOracle, entity: Entity, main: SceneView, within: Region | None
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
        """Region points, context points and the view mask of ``entity``."""
        cfg = self.config
        first = self._restrict(entity_points(main, entity), within)
        aim = first.mean(axis=0) if len(first) else aim_point(oracle.world, entity)
        cams = []
        if cfg.extra_views:
            az = np.arange(cfg.extra_views) * 360.0 / cfg.extra_views + 45.0
            cams = ring_cameras(
                aim, cfg.extra_size, cfg.extra_radius, cfg.extra_elevation_deg, az, cfg.extra_fovy_deg, "ground"
            )

        def keep(points: NDArray[np.float64]) -> NDArray[np.bool_]:
            ok = np.ones(len(points), bool)
            return ok if within is None else within.contains(points, cfg.within_margin)

        return gather(oracle, entity, main, cams, keep, cfg.voxel, cfg.context_radius)


def _view_words(view: Camera) -> str:
    """The view in a message: the Canvas's NOW view for the camera it shows, else the camera."""
    return "the NOW view" if view.name == "agentview" else f"the {view.name} view"
