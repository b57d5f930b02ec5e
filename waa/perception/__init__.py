"""The perception room: point-cloud sources, grounding backends and grasp proposals, one sub-room each.

:mod:`~waa.perception.sources` turns a world's state into a labelled cloud,
:mod:`~waa.perception.grounding` turns words into regions and points, and
:mod:`~waa.perception.grasps` turns a region's points into grasp seeds; each sub-room imports only those
below it (grasps ← grounding ← sources), and all of them the room's exceptions (:mod:`~waa.perception.errors`).
Every source returns a :class:`Capture` whose cloud carries a :class:`PointLabel` per point. Build one by
name with :func:`make_source` (``sim`` or ``rgbd``). Names are imported lazily so that importing one part
of the room does not load the others.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS: dict[str, str] = {
    "Capture": "sources.base",
    "CaptureError": "errors",
    "LABEL_NAMES": "sources.labels",
    "PerceptionError": "errors",
    "PointCloudSource": "sources.base",
    "PointLabel": "sources.labels",
    "RGBDSource": "sources.rgbd",
    "RGBDSourceConfig": "sources.rgbd",
    "RobotSurface": "sources.robot_surface",
    "RobotSurfaceConfig": "sources.robot_surface",
    "SimSource": "sources.sim",
    "SimSourceConfig": "sources.sim",
    "UnknownSourceError": "errors",
    "held_object_mask": "sources.labels",
    "make_source": "sources.base",
    "near_surface": "sources.robot_surface",
    "register_source": "sources.base",
    "source_names": "sources.base",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module 'waa.perception' has no attribute {name!r}")
    return getattr(importlib.import_module(f"waa.perception.{_EXPORTS[name]}"), name)
