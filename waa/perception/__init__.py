"""The perception room: point-cloud sources (grounding and grasp proposals live beside them).

Every source returns a :class:`Capture` whose cloud carries a :class:`PointLabel` per
point. Build one by name with :func:`make_source` (``sim`` or ``rgbd``). Names are
imported lazily so that importing one part of the room does not load the others.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS: dict[str, str] = {
    "Capture": "source",
    "CaptureError": "errors",
    "LABEL_NAMES": "labels",
    "PerceptionError": "errors",
    "PointCloudSource": "source",
    "PointLabel": "labels",
    "RGBDSource": "rgbd_source",
    "RGBDSourceConfig": "rgbd_source",
    "RobotSurface": "robot_surface",
    "RobotSurfaceConfig": "robot_surface",
    "SimSource": "sim_source",
    "SimSourceConfig": "sim_source",
    "UnknownSourceError": "errors",
    "held_object_mask": "labels",
    "make_source": "source",
    "near_surface": "robot_surface",
    "register_source": "source",
    "source_names": "source",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module 'waa.perception' has no attribute {name!r}")
    return getattr(importlib.import_module(f"waa.perception.{_EXPORTS[name]}"), name)
