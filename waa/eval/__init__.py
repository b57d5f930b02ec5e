"""Evaluation: run the paper's protocol over suites, resume it, and report it in the paper's tables.

Running::

    from waa.eval import EvalConfig, run_eval
    summary = run_eval(EvalConfig(out="runs/eval/scripted", suites=("robosuite",), episodes_per_task=6))

Every episode runs in a fresh process under a watchdog (:mod:`waa.eval.launch`), locally with
N workers or on a Ray cluster; each finished episode is appended to ``results.jsonl``, so a
re-run resumes. Reports: :func:`write_reports`; two runs side by side: :func:`compare_runs`.
"""

from waa.eval.compare import compare_rows, compare_runs
from waa.eval.config import EvalConfig, parse_pilot_options
from waa.eval.errors import EvalConfigError, EvalError, ResultsFormatError, RunMismatchError
from waa.eval.plan import EpisodeJob, choose_inits, make_batches, plan_episodes, split_of
from waa.eval.report import write_reports
from waa.eval.results import EpisodeRow, ResultsLog, read_rows
from waa.eval.runner import EvalSummary, pending_jobs, run_eval

__all__ = [
    "EpisodeJob",
    "EpisodeRow",
    "EvalConfig",
    "EvalConfigError",
    "EvalError",
    "EvalSummary",
    "ResultsFormatError",
    "ResultsLog",
    "RunMismatchError",
    "choose_inits",
    "compare_rows",
    "compare_runs",
    "make_batches",
    "parse_pilot_options",
    "pending_jobs",
    "plan_episodes",
    "read_rows",
    "run_eval",
    "split_of",
    "write_reports",
]
