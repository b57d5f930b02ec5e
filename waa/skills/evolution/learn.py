"""One learning run: demonstrations -> Learner -> Editor ⇄ Reviewer -> new library versions.

Each demonstration is segmented and shown to the Learner; each of its candidates goes through
the review loop against the library as it is at that moment; each accepted edit is committed
as its own version with provenance. A failed agent attempt paired with a human correction
branched from it becomes one teaching contrast instead of two demonstrations.
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from waa.models.client import ChatBackend
from waa.models.errors import EndpointError
from waa.models.transcript import Transcript
from waa.skills.demos import DemoError, Demonstration
from waa.skills.errors import SkillValidationError
from waa.skills.evolution.calls import demo_folder, run_folder, write_calls
from waa.skills.evolution.config import EvolutionConfig
from waa.skills.evolution.errors import EvolutionError
from waa.skills.evolution.learn_plan import DEFAULT_PER_TASK, LearnInput, read_inputs
from waa.skills.evolution.learner import learn_candidates
from waa.skills.evolution.review import EditOutcome, review_candidate
from waa.skills.evolution.teaching import learn_from_teaching
from waa.skills.history import commit, ensure_base, live_version, sync_live, writing
from waa.skills.library import SkillLibrary
from waa.skills.segment import segment

COUNTED = {"add": "added", "revise": "revised", "retire": "retired"}


@dataclass
class DemoReport:
    """What one demonstration (or teaching pair) gave."""

    name: str
    kind: str = "demonstration"
    frames: int = 0
    segments: int = 0
    candidates: int = 0
    outcomes: list[EditOutcome] = field(default_factory=list)
    versions: list[str] = field(default_factory=list)
    note: str = ""
    calls: Path | None = None

    def counts(self) -> dict[str, int]:
        out = {"added": 0, "revised": 0, "retired": 0, "deferred": 0}
        for o in self.outcomes:
            out[COUNTED.get(o.operation, "deferred") if o.status == "accepted" else "deferred"] += 1
        return out

    def line(self, i: int, n: int, before: str, after: str) -> str:
        c = self.counts()
        if self.note and not self.candidates:
            return f"[{i}/{n}] {self.name}: {self.note}"
        return (
            f"[{i}/{n}] {self.name} ({self.kind}): {self.frames} frames, {self.segments} segments, "
            f"{self.candidates} candidates -> added {c['added']}, revised {c['revised']}, retired {c['retired']}, "
            f"deferred {c['deferred']} (library v{before} -> v{after})" + (f"; {self.note}" if self.note else "")
        )


@dataclass
class LearnSummary:
    """The whole run."""

    library: Path
    start_version: str
    end_version: str = ""
    reports: list[DemoReport] = field(default_factory=list)

    def counts(self) -> dict[str, int]:
        out = {"added": 0, "revised": 0, "retired": 0, "deferred": 0}
        for r in self.reports:
            for k, v in r.counts().items():
                out[k] += v
        return out

    def line(self) -> str:
        c = self.counts()
        return (
            f"{len(self.reports)} demonstrations: added {c['added']}, revised {c['revised']}, retired {c['retired']}, "
            f"deferred {c['deferred']}; library {self.library} v{self.start_version} -> v{self.end_version}"
        )


def _models(learner: ChatBackend, editor: ChatBackend, reviewer: ChatBackend) -> dict[str, str]:
    return {"learner": learner.config.model, "editor": editor.config.model, "reviewer": reviewer.config.model}


def _edit_record(o: EditOutcome, cand: Any, demo: Demonstration, source: str, models: dict[str, str]) -> dict:
    p = o.proposal
    return {
        "operation": o.operation,
        "skill": p.skill if p else "",
        "rationale": p.rationale if p else "",
        "source": source,
        "demonstration": demo.name,
        "demonstration_path": str(demo.path),
        "frames": p.evidence_frames if p else [],
        "candidate": cand.to_dict(),
        "rounds": [{k: r[k] for k in ("round", "verdict", "issues")} for r in o.rounds],
        "verdict": o.rounds[-1]["verdict"] if o.rounds else None,
        "models": models,
    }


def learn(
    demo_paths: list[str | Path],
    library_root: str | Path,
    learner: ChatBackend,
    editor: ChatBackend,
    reviewer: ChatBackend,
    config: EvolutionConfig | None = None,
    restore: bool = True,
    on_demo: Callable[[str], None] | None = print,
    per_task: int = DEFAULT_PER_TASK,
) -> LearnSummary:
    """Grow the library at ``library_root`` from the demonstrations under ``demo_paths``.

    Args:
        per_task: Demonstrations of each task taken from demonstration files (see
            :mod:`~waa.skills.evolution.learn_plan`; episode folders are all taken).

    Raises:
        EvolutionError: If the library cannot be loaded (nothing is written then).
    """
    cfg = config or EvolutionConfig()
    root = Path(library_root)
    try:
        SkillLibrary.load(root)
    except SkillValidationError as e:
        raise EvolutionError(f"the library does not validate; fix it first ({e})") from e
    with writing(root), read_inputs(demo_paths, restore=restore, per_task=per_task) as inputs:
        return _learn(inputs, root, learner, editor, reviewer, cfg, on_demo)


def _learn(
    inputs: LearnInput,
    root: Path,
    learner: ChatBackend,
    editor: ChatBackend,
    reviewer: ChatBackend,
    cfg: EvolutionConfig,
    on_demo: Callable[[str], None] | None,
) -> LearnSummary:
    sync_live(root)
    ensure_base(root)
    summary = LearnSummary(root, live_version(root))
    failed_reads = [DemoReport(p, note=f"skipped: {why}") for p, why in inputs.failed]
    run = run_folder(root)
    n = len(inputs.entries) + len(failed_reads)
    models = _models(learner, editor, reviewer)
    for i, r in enumerate(failed_reads, start=1):
        summary.reports.append(r)
        if on_demo:
            on_demo(r.line(i, n, "", ""))
    for i, entry in enumerate(inputs.entries, start=len(failed_reads) + 1):
        before = live_version(root)
        try:
            demo = inputs.load(entry)  # a file's demonstration is replayed now, and let go after
        except DemoError as e:
            summary.reports.append(DemoReport(entry.name, note=f"skipped: {e}"))
            if on_demo:
                on_demo(summary.reports[-1].line(i, n, "", ""))
            continue
        report = DemoReport(demo.name, entry.kind, frames=len(demo.frames), note="; ".join(demo.notes))
        summary.reports.append(report)
        transcript = Transcript()
        calls_dir = demo_folder(run, i, demo.name)
        with transcript.recording():
            _process(
                entry.kind,
                demo,
                entry.pair,
                report,
                root,
                learner,
                editor,
                reviewer,
                cfg,
                models,
                transcript,
                calls_dir,
            )
        inputs.release(entry)
        if transcript.calls:
            report.calls = write_calls(calls_dir, transcript)
        if on_demo:
            on_demo(report.line(i, n, before, live_version(root)))
    summary.end_version = live_version(root)
    return summary


def _process(
    kind: str,
    demo: Demonstration,
    pair: tuple[Demonstration, int] | None,
    report: DemoReport,
    root: Path,
    learner: ChatBackend,
    editor: ChatBackend,
    reviewer: ChatBackend,
    cfg: EvolutionConfig,
    models: dict[str, str],
    transcript: Transcript,
    calls_dir: Path,
) -> None:
    """Learner, then the review loop and a commit per accepted candidate, for one plan entry."""
    try:
        if kind == "teaching":
            attempt, turn = pair
            result = learn_from_teaching(attempt, demo, turn, learner, cfg)
            report.segments = len(segment(demo))
        elif demo.success is False:
            report.note = "skipped: a failed attempt without a correction branched from it teaches nothing alone"
            result = None
        else:
            segs = segment(demo)
            report.segments = len(segs)
            result = learn_candidates(demo, segs, learner, cfg)
    except EndpointError as e:
        result, report.note = None, f"Learner failed: {e}"
    if result is not None:
        report.candidates = len(result.candidates)
        if result.problems:
            report.note = "the Learner's replies stayed malformed: " + "; ".join(result.problems)
        source = "teaching" if kind == "teaching" else "demonstration"
        for cand in result.candidates:
            library = SkillLibrary.load(root)
            prov = {"source": source, "demonstration": demo.name, "run": str(demo.path)}
            outcome = review_candidate(cand, demo, library, editor, reviewer, cfg, prov)
            report.outcomes.append(outcome)
            if outcome.status == "accepted" and outcome.staged is not None:
                try:
                    edit = _edit_record(outcome, cand, demo, source, models)
                    edit["calls"] = write_calls(calls_dir, transcript).relative_to(root).as_posix()
                    rec = commit(root, outcome.staged, edit)
                    report.versions.append(rec.version)
                except Exception as e:  # nothing of a failed commit reaches the live library
                    outcome.status, outcome.reason = "deferred", f"could not write the version: {e}"
                finally:
                    shutil.rmtree(outcome.staged.parent, ignore_errors=True)
