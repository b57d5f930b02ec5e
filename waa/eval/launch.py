"""Start one episode process and watch it: results as they appear, a wall-clock limit, crashes.

The process runs in its own session (process group), so the watchdog can kill it together
with anything it started (renderers, planners), and a Ctrl-C in the terminal reaches only
the runner, which then stops its workers itself. Output goes to a log file per process.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

from waa.eval.config import EvalConfig
from waa.eval.plan import EpisodeJob
from waa.eval.results import EpisodeRow
from waa.eval.worker import RESULT_FILE

POLL_S = 0.25
KILL_GRACE_S = 5.0


def worker_message(config: EvalConfig, jobs: list[tuple[EpisodeJob, Path]]) -> dict[str, Any]:
    """What ``waa.eval.worker`` reads on stdin: the jobs and the episode document they share."""
    return {
        "jobs": [{**j.to_record(), "folder": str(folder)} for j, folder in jobs],
        "episode": config.episode.to_dict(),
        "pilot_modules": list(config.pilot_modules),
        "spawned_at": time.time(),
    }


def _kill(proc: subprocess.Popen) -> None:
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            return
        try:
            proc.wait(KILL_GRACE_S)
            return
        except subprocess.TimeoutExpired:
            continue


def _log_tail(log: Path, n_chars: int = 300) -> str:
    """The log's last line (for a Python crash: the exception), then up to two lines before it."""
    try:
        text = log.read_text(encoding="utf-8", errors="replace").strip()
    except OSError:
        return ""
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    if not lines:
        return ""
    tail = lines[-1] + (f" (after: {' | '.join(lines[-3:-1])})" if len(lines) > 1 else "")
    return tail[:n_chars]


def _exit_text(rc: int) -> str:
    if rc < 0:
        try:
            return f"killed by {signal.Signals(-rc).name}"
        except ValueError:
            return f"killed by signal {-rc}"
    return f"exit code {rc}"


def _failed_row(
    job: EpisodeJob, config: EvalConfig, folder_rel: str, status: str, reason: str, elapsed_s: float
) -> EpisodeRow:
    return EpisodeRow(
        task=job.task,
        split=job.split,
        init_index=job.init_index,
        episode=job.episode,
        pilot=config.pilot,
        success=False,
        status=status,
        failure_reason=reason,
        wall_s=round(elapsed_s, 3),
        folder=folder_rel,
        finished_at=time.time(),
        host=socket.gethostname(),
    )


def run_process(
    jobs: list[EpisodeJob],
    config: EvalConfig,
    run_dir: Path,
    stop: threading.Event | None = None,
) -> list[EpisodeRow | None]:
    """Run ``jobs`` (one task's episodes, in order) in one fresh worker process.

    Returns:
        A row per job, or ``None`` for jobs that did not run (the process died or was killed
        earlier in the batch, or ``stop`` was set); those are not results and may be re-queued.
    """
    stop = stop or threading.Event()
    placed = [(j, j.folder(run_dir).resolve()) for j in jobs]
    for _, folder in placed:
        folder.mkdir(parents=True, exist_ok=True)
        (folder / RESULT_FILE).unlink(missing_ok=True)  # a stale result of an interrupted attempt
    log = run_dir / "logs" / f"{jobs[0].task.replace('/', '_')}_init_{jobs[0].init_index}.log"
    log.parent.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    t0 = time.monotonic()
    with open(log, "wb") as log_f:
        proc = subprocess.Popen(
            [sys.executable, "-m", "waa.eval.worker"],
            stdin=subprocess.PIPE,
            stdout=log_f,
            stderr=subprocess.STDOUT,
            start_new_session=True,
            env=env,
        )
    try:
        assert proc.stdin is not None
        proc.stdin.write(json.dumps(worker_message(config, placed)).encode())
        proc.stdin.close()
    except BrokenPipeError:
        pass  # it died at once; reported below with its exit code
    rows: list[EpisodeRow | None] = []
    limit = config.watchdog_limit_s
    try:
        for idx, (job, folder) in enumerate(placed):
            rel = os.path.relpath(folder, run_dir.resolve())
            t_ep = time.monotonic()
            deadline = t_ep + limit
            row = None
            while row is None:
                result = folder / RESULT_FILE
                if result.exists():
                    d = json.loads(result.read_text())
                    row = EpisodeRow.from_dict({**d, "folder": rel})
                    if idx == 0:
                        row.process_s = round(time.monotonic() - t0, 3)
                    break
                if stop.is_set():
                    _kill(proc)
                    return rows + [None] * (len(placed) - len(rows))
                rc = proc.poll()
                if rc is not None:
                    if result.exists():
                        continue
                    reason = f"worker died ({_exit_text(rc)}) before the episode ended"
                    tail = _log_tail(log)
                    row = _failed_row(
                        job, config, rel, "crashed", f"{reason}: {tail}" if tail else reason, time.monotonic() - t_ep
                    )
                elif time.monotonic() > deadline:
                    _kill(proc)
                    row = _failed_row(
                        job,
                        config,
                        rel,
                        "timeout",
                        f"watchdog: no result within {limit:.0f} s; the worker was killed",
                        time.monotonic() - t_ep,
                    )
                else:
                    time.sleep(POLL_S)
            rows.append(row)
            if row.status != "finished" and proc.poll() is not None:
                return rows + [None] * (len(placed) - len(rows))
        try:
            proc.wait(KILL_GRACE_S * 2)  # it has nothing left to do; closing the world may take a moment
        except subprocess.TimeoutExpired:
            _kill(proc)
        return rows
    finally:
        if proc.poll() is None:
            _kill(proc)
