"""``waa eval``: plan the episodes, skip the finished ones, run the rest, write the reports.

A run folder holds ``run.json`` (the settings), ``results.jsonl`` (a row per finished
episode, appended as each ends), ``episodes/<task>/init_<n>/`` (the traces and
``report.html``), ``logs/`` (one per process) and the generated reports. Re-running the
same command in the same folder runs only the episodes without a row; a folder made with
different pilot or harness settings is refused rather than mixed.
"""

from __future__ import annotations

import importlib
import json
import os
import signal
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from waa.eval.config import EvalConfig
from waa.eval.errors import EvalConfigError, RunMismatchError
from waa.eval.files import write_atomic
from waa.eval.plan import EpisodeJob, make_batches, plan_episodes
from waa.eval.progress import Progress
from waa.eval.report import RUN_FILE, read_run_file, write_reports
from waa.eval.results import ResultsLog


@dataclass
class EvalSummary:
    """What one invocation did.

    Attributes:
        run_dir: The results folder.
        planned: Episodes of the run.
        skipped: Planned episodes already finished before this invocation.
        ran: Episodes finished by this invocation.
        successes: Successes among ``ran``.
        interrupted: Whether Ctrl-C (or SIGTERM) stopped it; re-run the command to finish.
        reports: Paths of the generated reports.
    """

    run_dir: Path
    planned: int
    skipped: int
    ran: int = 0
    successes: int = 0
    interrupted: bool = False
    reports: list[Path] = field(default_factory=list)

    @property
    def complete(self) -> bool:
        return not self.interrupted and self.skipped + self.ran >= self.planned


def _check_run_file(run_dir: Path, config: EvalConfig) -> None:
    path = run_dir / RUN_FILE
    identity = config.identity()
    previous = read_run_file(run_dir) if run_dir.is_dir() else None  # a folder from elsewhere: read as data
    if previous is not None:
        old = previous.get("identity")
        old = old if isinstance(old, dict) else {}
        diff = sorted(k for k in set(old) | set(identity) if old.get(k) != identity.get(k))
        if diff:
            detail = ", ".join(f"{k}: {old.get(k)!r} -> {identity.get(k)!r}" for k in diff)
            raise RunMismatchError(
                f"{run_dir} holds a run with other settings ({detail}); "
                "use another --out, or the same settings to resume it"
            )
    record = {"identity": identity, "config": config.to_record(), "updated_at": time.time()}
    run_dir.mkdir(parents=True, exist_ok=True)
    write_atomic(path, json.dumps(record, indent=2, default=str))


def _check_pilot(config: EvalConfig) -> None:
    from waa.agents.pilot import pilot_names

    for mod in config.pilot_modules:
        try:
            importlib.import_module(mod)
        except ImportError as e:
            raise EvalConfigError(f"cannot import pilot module {mod!r}: {e}") from None
    if config.pilot not in pilot_names():
        raise EvalConfigError(f"unknown pilot {config.pilot!r}; pilots are: {', '.join(pilot_names())}")


def pending_jobs(config: EvalConfig) -> tuple[list[EpisodeJob], list[EpisodeJob]]:
    """(all planned episodes, those still to run) given the rows already in the folder."""
    jobs = plan_episodes(config)
    log = ResultsLog(config.run_dir)
    done = {r.key: r for r in log.rows()} if os.path.lexists(log.path) else {}  # a link out is refused there

    def needed(j: EpisodeJob) -> bool:
        r = done.get(j.key)
        return r is None or (config.retry_crashed and r.status != "finished")

    return jobs, [j for j in jobs if needed(j)]


def _backend(config: EvalConfig):
    if config.ray_address:
        from waa.eval.ray_backend import RayBackend

        return RayBackend(config, config.run_dir)
    from waa.eval.local import LocalBackend

    return LocalBackend(config, config.run_dir)


def run_eval(config: EvalConfig, bar: bool | None = None, echo: Callable[[str], None] = print) -> EvalSummary:
    """Run (or resume) an evaluation and write its reports.

    Args:
        config: The evaluation.
        bar: Show a progress bar (``None``: when stderr is a terminal).
        echo: Where status lines go.

    Raises:
        EvalConfigError: Bad settings (unknown suite or pilot, impossible init plan).
        RunMismatchError: The folder holds a run with other settings.
    """
    run_dir = config.run_dir
    _check_pilot(config)
    jobs, todo = pending_jobs(config)
    _check_run_file(run_dir, config)
    summary = EvalSummary(run_dir, planned=len(jobs), skipped=len(jobs) - len(todo))
    log = ResultsLog(run_dir)
    backend = _backend(config) if todo else None
    if backend is not None:
        echo(
            f"waa eval: {len(jobs)} episodes planned, {summary.skipped} already done, {len(todo)} to run "
            f"on {backend.describe()}; results in {run_dir}"
        )
    old_term = signal.signal(signal.SIGTERM, signal.default_int_handler)  # SIGTERM stops like Ctrl-C
    progress = Progress(len(jobs), summary.skipped, bar=bar)
    try:
        if backend is not None:
            for row in backend.run(make_batches(todo, config.episodes_per_process)):
                log.append(row)
                summary.ran += 1
                summary.successes += int(row.success)
                progress.update(row)
    except KeyboardInterrupt:
        summary.interrupted = True
    finally:
        # Clean-up is short and bounded; a second Ctrl-C must not cut it (and skip the reports).
        old_int = signal.signal(signal.SIGINT, signal.SIG_IGN)
        try:
            progress.close()
            if backend is not None:
                backend.stop()
            if os.path.lexists(log.path):
                summary.reports = write_reports(run_dir)
        finally:
            signal.signal(signal.SIGTERM, old_term)
            signal.signal(signal.SIGINT, old_int)
    if summary.interrupted:
        left = summary.planned - summary.skipped - summary.ran
        echo(f"waa eval: interrupted; {left} episode(s) left; run the same command again to finish them")
    return summary
