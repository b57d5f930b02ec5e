"""Repeatability: the same scripted eval run twice gives the same results, turn for turn."""

import json
import subprocess
import sys
from pathlib import Path

from waa.eval import read_rows

EVAL = ["--tasks", "robosuite/lift", "--inits", "0", "1", "--episodes", "2", "--workers", "1", "--no-bar"]


def _run(out: Path) -> list[tuple]:
    proc = subprocess.run(
        [sys.executable, "-m", "waa.cli", "eval", *EVAL, "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    rows = []
    for r in sorted(read_rows(out), key=lambda r: (r.task, r.init_index)):
        turns = (out / r.folder / "turns.jsonl").read_text().splitlines()
        calls = [
            (d["call"]["name"], json.dumps(d["call"]["arguments"], sort_keys=True)) for d in map(json.loads, turns)
        ]
        rows.append((r.task, r.init_index, r.success, r.turns, r.physical_ops, calls))
    return rows


def test_two_runs_of_the_same_eval_agree(tmp_path):
    """Two consecutive runs of a two-episode eval give identical rows (success, turns, operations) and calls."""
    first, second = _run(tmp_path / "a"), _run(tmp_path / "b")
    assert len(first) == 2 and {r[1] for r in first} == {0, 1}
    assert [r[:5] for r in first] == [r[:5] for r in second]
    for a, b in zip(first, second, strict=True):
        assert a[5] == b[5], f"{a[0]} init {a[1]}: the tool calls differ between runs"
