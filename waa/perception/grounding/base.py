"""Grounding backends: words -> a segmented region or a 3-D anchor in the current scene.

They serve the paper's ``detect_region(query, within_region_id?)`` and
``locate_point(query, within_region_id?, force_refresh?)``. A backend is registered by
name and built with :func:`make_grounding`; its class attribute :attr:`GroundingBackend.privileged`
says whether it reads simulator-only information, so a trace can record it. Failures are
:class:`GroundingError` subclasses whose messages say what to try instead.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING

from waa.perception.errors import PerceptionError
from waa.perception.grounding.types import Instance, Point, Region
from waa.registry import Registered, Registry
from waa.world.camera import Camera

if TYPE_CHECKING:
    from waa.world.base import World


class GroundingError(PerceptionError):
    """A query could not be grounded (the message says why and what to try)."""


class NoMatchError(GroundingError):
    """No object, part or region of the scene matches the query's words.

    Attributes:
        candidates: The scene's names a backend matched against (simulator labels for ``sim``; the
            message says them in words).
        regions: Those of ``candidates`` that are goal regions.
    """

    def __init__(self, message: str, candidates: list[str] | None = None, regions: list[str] | None = None) -> None:
        super().__init__(message)
        self.candidates = list(candidates or [])
        self.regions = list(regions or [])


class NotVisibleError(GroundingError):
    """The query matched something, but none of it is visible (occluded or out of view)."""


class EmptyRegionError(GroundingError):
    """A region without points (nothing to grasp or restrict to)."""


class UnknownGroundingError(GroundingError, KeyError):
    """A backend name that is not registered; the message lists the valid ones."""

    def __str__(self) -> str:  # KeyError would otherwise quote the message
        return str(self.args[0]) if self.args else ""


class GroundingBackend(Registered, ABC):
    """Resolves natural-language queries against a world's current state.

    Subclasses set :attr:`name`, :attr:`config_class` and :attr:`privileged` and implement
    :meth:`detect_region` and :meth:`locate_point`. Neither may change the world.
    """

    @abstractmethod
    def detect_region(self, world: World, query: str, view: Camera, within: Region | None = None) -> Region:
        """Segment what ``query`` names in ``view``.

        Args:
            world: The world in its current state (not changed).
            query: What to find, in words (``"black bowl"``, ``"top drawer handle"``).
            view: The camera whose depth gives the visible points and whose image the
                mask and bounding box refer to.
            within: Only consider points inside this earlier region's box.

        Raises:
            GroundingError: No match (with the candidates), nothing visible, bad query.
        """

    @abstractmethod
    def locate_point(
        self,
        world: World,
        query: str,
        view: Camera,
        within: Region | None = None,
        force_refresh: bool = False,
    ) -> Point:
        """A 3-D anchor for the spot ``query`` describes (``"centre of the plate"``).

        Args:
            world: The world in its current state (not changed).
            query: The spot, in words.
            view: The camera the anchor's pixel refers to.
            within: Only consider points inside this earlier region's box.
            force_refresh: Recompute even when an estimate for the same query and world
                state is cached.
        """

    def reset(self) -> None:
        """Forget any cache (a new world or task)."""

    def observe_canvas(self, canvas: object) -> None:
        """The Canvas the pilot is shown this turn (a backend that lifts clicks on it keeps it)."""


# The built-in backends register themselves on import; importing them lazily keeps this
# module free of simulator dependencies for code that only needs the types.
BACKENDS: Registry[GroundingBackend] = Registry(
    "grounding backend",
    UnknownGroundingError,
    ("waa.perception.grounding.sim", "waa.perception.grounding.vlm", "waa.perception.grounding.human"),
)
register_grounding = BACKENDS.register
grounding_names = BACKENDS.names
make_grounding = BACKENDS.make


__all__ = [
    "EmptyRegionError",
    "GroundingBackend",
    "GroundingError",
    "Instance",
    "NoMatchError",
    "NotVisibleError",
    "Point",
    "Region",
    "UnknownGroundingError",
    "grounding_names",
    "make_grounding",
    "register_grounding",
]
