"""The episode process: ``python -m waa.eval.worker`` reads its jobs as JSON on stdin.

Jobs come on stdin, not on the command line or in a file, so pilot options such as API
keys never touch the disk. For each job the worker makes a fresh pilot, runs the episode
into its folder and writes ``eval_result.json`` there (atomically) before starting the
next one; the runner's watchdog reads those files, so a worker that dies mid-episode loses
only that episode. A Python exception in an episode is recorded as ``crashed`` with its
reason and the worker carries on.
"""

from __future__ import annotations

import json
import socket
import sys
import time
import traceback
from pathlib import Path
from typing import Any

RESULT_FILE = "eval_result.json"


def _build_s(folder: Path, t_before: float) -> float | None:
    try:
        started = json.loads((folder / "episode.json").read_text())["timings"]["started_at"]
    except (OSError, ValueError, KeyError, TypeError):
        return None
    return round(started - t_before, 3)


def _library(episode: dict[str, Any]) -> dict[str, Any] | None:
    """Name, version and hash of the episode document's (pinned) skill library; ``None`` for zero-shot."""
    s = episode.get("skills") or {}
    return {k: s.get(k) for k in ("name", "version", "hash")} if s.get("path") else None


def run_job(job: dict[str, Any], msg: dict[str, Any]) -> dict[str, Any]:
    """Run one episode and return its row (as a dict); never raises for an episode failure."""
    from waa.episode.config import EpisodeConfig
    from waa.episode.loop import run_episode
    from waa.eval.results import usage_fields
    from waa.models.transcript import numeric_counters

    folder = Path(job["folder"])
    row: dict[str, Any] = {
        "task": job["task"],
        "split": job["split"],
        "init_index": job["init_index"],
        "episode": job["episode"],
        "pilot": msg["episode"]["pilot"]["type"],
        "host": socket.gethostname(),
        "skills": _library(msg["episode"]),
    }
    t_before = time.time()
    print(f"episode {job['task']} init {job['init_index']} -> {folder}", flush=True)
    try:
        config = EpisodeConfig.from_dict(
            {**msg["episode"], "task": job["task"], "init": job["init_index"], "out": str(folder)}
        )
        r = run_episode(config, overwrite=True)
    except Exception as e:  # the episode failed, the worker did not: record why and go on
        traceback.print_exc()
        sys.stdout.flush()
        return {
            **row,
            "success": False,
            "status": "crashed",
            "failure_reason": f"worker error: {type(e).__name__}: {e}",
            "wall_s": round(time.time() - t_before, 3),
            "build_s": _build_s(folder, t_before),
        }
    usage = numeric_counters(r.usage)
    return {
        **row,
        "success": r.success,
        "status": "finished",
        "turns": r.turns,
        "physical_ops": r.physical_ops,
        "wall_s": round(r.wall_s, 3),
        "failure_reason": r.failure_reason,
        "terminated_by": r.terminated_by,
        "build_s": _build_s(folder, t_before),
        "usage": usage,
        "usage_by_role": r.usage_by_role,
        **usage_fields(usage),
    }


def _exit_with_parent(parent: int) -> None:
    """End this process when the runner that started it is gone (it was killed, or its node lost it)."""
    import os
    import threading

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(2.0)
        os._exit(3)

    threading.Thread(target=watch, daemon=True).start()


def main() -> int:
    import os

    t_start = time.time()
    parent = os.getppid()
    msg = json.loads(sys.stdin.read())
    _exit_with_parent(parent)
    import importlib

    import waa  # noqa: F401  (rendering / threading environment before mujoco loads)
    import waa.episode.loop  # noqa: F401  (the heavy imports, timed as start-up)
    from waa.traces.writer import write_json_atomic

    for mod in msg.get("pilot_modules", []):
        importlib.import_module(mod)
    ready = time.time()
    startup = round(ready - msg.get("spawned_at", t_start), 3)
    for i, job in enumerate(msg["jobs"]):
        row = run_job(job, msg)
        row["startup_s"] = startup if i == 0 else None
        row["finished_at"] = time.time()
        write_json_atomic(Path(job["folder"]) / RESULT_FILE, row)
    return 0


if __name__ == "__main__":
    sys.exit(main())
