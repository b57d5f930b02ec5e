"""The request a served pilot sends for an exported row (shared by the parity and serving tests)."""

from __future__ import annotations

import base64
import json


def served_messages(row) -> list[dict]:
    """The request a pilot sends for the row's messages: image parts as ``image_url`` data URLs."""
    images = iter(row["images"])
    out = []
    for m in json.loads(row["messages"]):
        content = m["content"]
        if not isinstance(content, str):
            content = [
                p
                if p["type"] == "text"
                else {
                    "type": "image_url",
                    "image_url": {"url": "data:image/png;base64," + base64.b64encode(next(images)).decode()},
                }
                for p in content
            ]
        out.append({"role": m["role"], "content": content})
    return out
