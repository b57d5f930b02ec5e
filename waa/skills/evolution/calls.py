"""Every Learner / Editor / Reviewer call of a learning run, kept beside the library's history.

One folder per demonstration under ``<library>/.history/learning/<run>/``: ``calls.jsonl``
(each call exactly as sent, images as ``waa-image:images/<sha>.png`` references, the reply,
the usage) and ``images/`` (the bytes). A version record names the file, so each change can be
traced back to what every role saw and answered.
"""

from __future__ import annotations

import json
import os
import re
import time
from pathlib import Path

from waa.models.transcript import Transcript
from waa.skills.history import HISTORY_DIR

LEARNING_DIR = "learning"


def run_folder(library: Path) -> Path:
    """A new folder for one ``learn`` run (UTC time, made unique)."""
    base = Path(library) / HISTORY_DIR / LEARNING_DIR / time.strftime("%Y%m%dT%H%M%SZ", time.gmtime())
    folder, k = base, 2
    while folder.exists():
        folder, k = base.with_name(f"{base.name}-{k}"), k + 1
    return folder


def demo_folder(run: Path, index: int, name: str) -> Path:
    return run / f"{index:03d}_{re.sub(r'[^A-Za-z0-9_.-]+', '_', name)[:60]}"


def write_calls(folder: Path, transcript: Transcript) -> Path:
    """Write ``calls.jsonl`` and the images of ``transcript`` into ``folder`` (replaced atomically)."""
    folder.mkdir(parents=True, exist_ok=True)
    for call in transcript.calls:
        for rel, data in call.images.items():
            path = folder / rel
            if not path.exists():
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_bytes(data)
    out = folder / "calls.jsonl"
    tmp = out.with_name(out.name + ".tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        for call in transcript.calls:
            f.write(json.dumps(call.to_record(), ensure_ascii=False) + "\n")
    os.replace(tmp, out)
    return out
