"""The Canvas of a replayed demonstration at every segment boundary.

A trace recorded the Canvas the pilot saw at every turn; a demonstration file recorded camera
frames at best. After a replay the demonstration is segmented (with the thresholds of its source)
and, for every frame a segment cites (its first and last frame and the first one after its
events), the state is restored again and the workspace composes the Canvas our pilot would see
there: NOW, the Contact views chosen around the interaction, the wrist view, each panel with its
calibration. The Contact views centre on the object the segment's events name, when it is a
movable one. The Canvases are kept PNG-encoded on the demonstration
(:attr:`~waa.skills.demos.types.Demonstration.canvases`); :class:`CanvasWriter` puts them on disk.
"""

from __future__ import annotations

import io
import json
import os
import re
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image

from waa.skills.demos.sim_probe import StateProbe
from waa.skills.demos.types import Demonstration, ReplayCanvas


def canvas_name(frame: int) -> str:
    """Where the Canvas of ``frame`` is written, relative to a demonstration's Canvas folder."""
    return f"frame_{frame:06d}.png"


def boundary_frames(segments: list[Any]) -> dict[int, list[str]]:
    """Every frame the segments cite, with the objects their events name there."""
    out: dict[int, list[str]] = {}
    for s in segments:
        for i in s.frames:
            out.setdefault(i, [])
        for e in s.events:
            for i in (e.frame, e.after):
                out.setdefault(i, [])
                out[i] += [o for o in e.objects if o not in out[i]]
    return dict(sorted(out.items()))


def _target(demo: Demonstration, frame: int, objects: list[str]) -> np.ndarray | None:
    """Where the Contact views look: the first movable object named at ``frame`` (else the hand)."""
    priv = demo.frame(frame).privileged
    for o in objects:
        if priv is not None and o in priv.object_positions:
            return np.asarray(priv.object_positions[o], dtype=np.float64)
    return None


def add_canvases(
    demo: Demonstration, probe: StateProbe, snapshot: Callable[[int], dict[str, Any]], workspace: Any = None
) -> None:
    """Compose the Canvas of every boundary frame of ``demo`` (see the module docstring).

    Args:
        probe: The world the demonstration was replayed in.
        snapshot: The world snapshot of a frame.
        workspace: A :class:`~waa.workspace.builder.WorkspaceConfig` (default: the harness's).
    """
    from waa.perception.sources.base import make_source
    from waa.skills.segment import segment
    from waa.workspace.builder import VisualWorkspace

    ws = VisualWorkspace(make_source("sim"), workspace)
    source = ""
    try:
        for t, objects in boundary_frames(segment(demo)).items():
            probe.world.set_state(snapshot(t))
            canvas = ws.build_canvas(probe.world, target=_target(demo, t, objects))
            canvas.meta.update({"demonstration": demo.name, "frame": t, "task": demo.task})
            buf = io.BytesIO()
            Image.fromarray(canvas.image).save(buf, "PNG")
            demo.canvases[t] = ReplayCanvas(buf.getvalue(), canvas.calibration())
            frame = demo.frame(t)
            frame.image, frame.calibration = f"canvas/{canvas_name(t)}", demo.canvases[t].calibration
            if canvas.meta.get("privileged"):
                source = f"Canvas: {canvas.meta.get('source')} point cloud"
    finally:
        ws.close()
    if source and source not in demo.privileged_sources:
        demo.privileged_sources.append(source)


def _folder_name(demo: Demonstration) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", demo.name).strip("._") or "demonstration"


def _replace(tmp: Path, target: Path) -> None:
    """Rename the fresh folder ``tmp`` over ``target``: whatever was there (a folder, a file, a link) goes."""
    if target.is_symlink() or target.is_file():
        target.unlink()
    elif target.is_dir():
        shutil.rmtree(target)
    os.replace(tmp, target)


class CanvasWriter:
    """Writes demonstrations' Canvases (PNG + calibration JSON) into ``folder``, a subfolder each.

    ``folder`` and each subfolder are built fresh beside where they go and renamed into place, so an
    old one (or a link of that name: the default lies inside a demonstration folder from elsewhere) is
    replaced, never written through. Nothing is made until a demonstration with Canvases comes.
    """

    def __init__(self, folder: Path) -> None:
        self.folder = Path(folder)
        self._made = False

    def write(self, demo: Demonstration) -> dict[str, str]:
        """Write ``demo``'s Canvases; frame -> the written PNG, relative to ``folder``'s parent."""
        if not demo.canvases:
            return {}
        if not self._made:
            _replace(Path(tempfile.mkdtemp(prefix=f".{self.folder.name}.", dir=self.folder.parent)), self.folder)
            self._made = True
        sub = self.folder / _folder_name(demo)
        tmp = Path(tempfile.mkdtemp(prefix=f".{sub.name}.", dir=self.folder))
        out = {}
        try:
            for t, c in sorted(demo.canvases.items()):
                png = tmp / canvas_name(t)
                png.write_bytes(c.png)
                png.with_suffix(".json").write_text(json.dumps(c.calibration, indent=1), encoding="utf-8")
                out[str(t)] = f"{self.folder.name}/{sub.name}/{png.name}"
            _replace(tmp, sub)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise
        return out
