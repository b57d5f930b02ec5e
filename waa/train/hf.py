"""The Hugging Face ``datasets`` copy of an export (``hf/``, images embedded), read by ``waa train``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

#: Columns of a row, as stored (``messages``, ``tools`` and ``call`` are JSON text: their parts vary in shape).
COLUMNS = (
    "id",
    "messages",
    "tools",
    "images",
    "target",
    "call",
    "tool",
    "split",
    "task",
    "init",
    "turn",
    "episode",
    "pilot",
    "privileged",
    "recovery",
    "input_source",
    "rendered",
)


def features() -> Any:
    from datasets import Features, Image, List, Value

    text = Value("string")
    return Features(
        {
            "id": text,
            "messages": text,
            "tools": text,
            "images": List(Image()),
            "target": text,
            "call": text,
            "tool": text,
            "split": text,
            "task": text,
            "init": Value("int32"),
            "turn": Value("int32"),
            "episode": text,
            "pilot": text,
            "privileged": Value("bool"),
            "recovery": text,
            "input_source": text,
            "rendered": Value("bool"),
        }
    )


def save_hf(out: Path, rows: list[dict[str, Any]], splits: list[str]) -> Path:
    """Write ``out/hf`` as a ``DatasetDict`` with one dataset per non-empty split."""
    from datasets import Dataset, DatasetDict

    def record(r: dict[str, Any]) -> dict[str, Any]:
        d = {k: r[k] for k in COLUMNS}
        d["call"] = json.dumps(r["call"])
        d["images"] = [{"bytes": (out / p).read_bytes(), "path": p} for p in r["images"]]
        return d

    def columns(split: str) -> dict[str, list[Any]]:
        recs = [record(r) for r in rows if r["split"] == split]
        return {k: [r[k] for r in recs] for k in COLUMNS}

    # An empty split would be written as zero shards, which `load_from_disk` cannot read back: leave it out.
    present = [s for s in splits if any(r["split"] == s for r in rows)]
    data = DatasetDict({s: Dataset.from_dict(columns(s), features=features()) for s in present})
    path = out / "hf"
    data.save_to_disk(str(path))
    return path
