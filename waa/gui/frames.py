"""What the page is sent each turn: the view as JSON and the Canvas as image bytes.

The JSON carries everything the agent is shown besides the image (instruction, control
context with budgets, feedback, the coordinate sentence), the Canvas calibration (panel
rectangles and cameras, so the page knows which panel a pixel is in), the finger-pad midpoint,
and the tool definitions the forms are generated from.
"""

from __future__ import annotations

import io
import time
from typing import Any

from PIL import Image

from waa.agents.pilot import PilotView
from waa.tools import MainToolsConfig, main_registry

#: Media type of the live Canvas: uncompressed BMP is lossless and ~50x cheaper to encode than PNG
#: (2 ms against ~100 ms for a 652x692 Canvas on a busy 2-core machine); on localhost size does not matter.
FRAME_TYPE = "image/bmp"


def canvas_frame(view: PilotView) -> bytes:
    """The Canvas at full resolution, losslessly, as :data:`FRAME_TYPE`."""
    buf = io.BytesIO()
    Image.fromarray(view.canvas.image).save(buf, format="BMP")
    return buf.getvalue()


def tool_catalogue(view: PilotView) -> list[dict[str, Any]]:
    """The definitions (class, description, JSON schema, example) of exactly the tools the view offers."""
    offered = [t["function"]["name"] for t in view.tools]
    by_name = {d["name"]: d for d in main_registry(MainToolsConfig(finish_task="finish_task" in offered)).describe()}
    out = []
    for t in view.tools:
        f = t["function"]
        d = by_name.get(f["name"], {"class": "query", "moves_robot": False, "example": {}})
        out.append({**d, "name": f["name"], "description": f["description"], "parameters": f["parameters"]})
    return out


def view_message(view: PilotView, seq: int, awaiting: bool) -> dict[str, Any]:
    """JSON part of one published view (the image follows as a binary message with the same ``seq``)."""
    fb = view.feedback
    return {
        "type": "view",
        "seq": seq,
        "image_type": FRAME_TYPE,
        "t_pub": time.time(),
        "turn": view.turn,
        "awaiting": awaiting,
        "instruction": view.instruction,
        "context": view.context,
        "coordinate_text": view.coordinate_text,
        "profile": view.profile.name,
        "feedback": None if fb is None else {"ok": fb.ok, "message": fb.message, "data": fb.data},
        "calibration": view.canvas.calibration(),
        "tcp": None if view.canvas.tcp is None else [float(v) for v in view.canvas.tcp],
        "tools": tool_catalogue(view),
    }
