"""The visual action workspace: Contact views, panel rendering and shading, the Canvas,
ghost preview and drag conversion (and the references / control context). Coordinate
profiles live in :mod:`waa.models.coordinates`.

Entry points: :class:`VisualWorkspace` (one Canvas per turn, drags on the last one)
and :func:`write_canvas` (what ``waa canvas`` runs). Names are imported lazily, so
``import waa.workspace.references`` stays free of the rendering stack.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS: dict[str, str] = {
    "AXES": "drag",
    "Anchor": "overlays",
    "CameraBatch": "camera_batch",
    "Canvas": "canvas",
    "ContactViewConfig": "contact_views",
    "ContactViews": "contact_views",
    "CoordinateError": "errors",
    "DragArrow": "overlays",
    "DragConfig": "drag",
    "DragCrossPanelError": "errors",
    "DragDegenerateError": "errors",
    "DragEmptyStartError": "errors",
    "DragError": "errors",
    "DragNotInContactViewError": "errors",
    "DragOccludedStartError": "errors",
    "DragOutOfCanvasError": "errors",
    "DragResult": "drag",
    "DragStationaryStartError": "errors",
    "GHOST_COLOR": "ghost",
    "GhostSpec": "ghost",
    "InteractionRegion": "region",
    "Overlays": "builder",
    "Panel": "canvas",
    "PanelRender": "splat",
    "panel_horizontal": "drag",
    "RegionMark": "overlays",
    "ShadingConfig": "shading",
    "SplatConfig": "splat",
    "ViewSelectionError": "errors",
    "VisualWorkspace": "builder",
    "WorkspaceConfig": "builder",
    "WorkspaceError": "errors",
    "candidate_grid": "contact_views",
    "candidate_views": "contact_views",
    "compose_canvas": "canvas",
    "convert_drag": "drag",
    "draw_ghost": "ghost",
    "fill_gaps": "splat",
    "framing_score": "contact_terms",
    "framing_scores": "contact_terms",
    "ghost_points": "ghost",
    "horizontal_angle_deg": "contact_terms",
    "horizontal_angles_deg": "contact_terms",
    "interaction_region": "region",
    "redundancy_penalty": "contact_terms",
    "render_points": "splat",
    "sample_proposal_ghost": "snapshot",
    "select_contact_views": "contact_views",
    "shade_panel": "shading",
    "stability_penalties": "contact_terms",
    "stability_penalty": "contact_terms",
    "visibility_score": "contact_terms",
    "visibility_scores": "contact_terms",
    "visible_fraction": "contact_terms",
    "visible_fractions": "contact_terms",
    "write_canvas": "snapshot",
    "zbuffer_splat": "splat",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module 'waa.workspace' has no attribute {name!r}")
    return getattr(importlib.import_module(f"waa.workspace.{_EXPORTS[name]}"), name)
