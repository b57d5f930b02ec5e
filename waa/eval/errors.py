"""Errors of the evaluation runner."""

from __future__ import annotations


class EvalError(Exception):
    """Base class: an evaluation could not be planned, run or reported."""


class EvalConfigError(EvalError, ValueError):
    """A setting of an evaluation is invalid (unknown suite, bad budget, malformed option)."""


class RunMismatchError(EvalError):
    """The results folder holds a run with different settings; resuming would mix two runs."""


class ResultsFormatError(EvalError):
    """A results folder or ``results.jsonl`` cannot be read."""
