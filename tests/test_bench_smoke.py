"""Every script in ``bench/`` still runs: each with ``--smoke`` in a subprocess, its summary line checked.

A bench that no test runs rots (``bench/eval.py`` once stopped at an ``EvalConfig`` field that
had moved). ``--smoke`` makes each one tiny (one lift episode, one repeat, a few targets), so
this costs about two minutes on two cores; the figures themselves are not checked, only that
the script finishes and prints the line other scripts and people read.
"""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

#: Each bench runs in a subprocess guarded at 600 s; the test itself may take that long under load.
pytestmark = pytest.mark.timeout(660)

ROOT = Path(__file__).resolve().parents[1]
BENCH = ROOT / "bench"

#: Per script: the summary line it must print (a regex matched at the start of a line), whether
#: that line must be the last, and the arguments besides ``--smoke`` (``{tmp}``: a fresh folder).
#: A script missing here is still run; only its exit status is checked.
SUMMARY: dict[str, tuple[str, bool, tuple[str, ...]]] = {
    "canvas.py": (r"rgbd\s+over tasks: Canvas median \d+ ms", True, ()),
    "context.py": (r"mean input tokens per main-agent call: \d+ \(OpenAI rule\)", True, ("--out", "{tmp}")),
    "eval.py": (
        r"episodes/h \(fresh process per episode\): 1 worker \d+ \| 2 workers (\d+|-)$",
        True,
        ("--out", "{tmp}"),
    ),
    "evolution.py": (r"Editor first request \(.+\): \d+ system \+ \d+ user text tokens, \d+ images", True, ()),
    "export.py": (r"waa export rerun \(with recomputed point clouds\): \d+ turns", True, ("--out", "{tmp}")),
    "grasps.py": (r"propose_grasps ms: median [\d.]+ \| p90 [\d.]+$", True, ()),
    "grounding.py": (r"medians over all queries: 1 view \d+ ms, 5 views \d+ ms, point \d+ ms, grasp \d+ ms", True, ()),
    "gui.py": (r"harness Canvas -> browser decoded: median \d+ ms", True, ()),
    "motion.py": (r"ALL\s+[\d.]+ /\s+[\d.]+", False, ()),
    "pilot.py": (r"\| robosuite/lift \| \d/1 \|", False, ("--out", "{tmp}")),
    "request_size.py": (r"request bytes per Canvas \(median\): png \d+ \| jpeg \d+ \| webp \d+$", True, ()),
    "replay.py": (r"replay \+ segmentation per demonstration: median [\d.]+ s over \d+", True, ()),
    "scripted_articulated.py": (r"libero_pro/goal_swap/0\s+\d/1", True, ("--out", "{tmp}")),
    "skills.py": (r"mean\s+\d+\s+\d+", True, ()),
    "tools_traces.py": (r"open \d+ turns: [\d.]+ ms; HTML report: [\d.]+ ms", True, ()),
    "train.py": (r"train on \w+: 1 steps x 4 examples in [\d.]+ s", True, ("--out", "{tmp}")),
    "turn.py": (
        r"median harness ms per turn: query \S+ \| proposal \S+ \| execution \S+ \| canvas \S+$",
        True,
        ("--out", "{tmp}"),
    ),
    "world.py": (r"\| robosuite/lift \| [\d.]+ \|", False, ()),
}


def _needs(script: str) -> None:
    """Skip a bench whose optional extra is not installed here."""
    if script == "gui.py":
        pytest.importorskip("playwright.sync_api", reason="the GUI bench drives chromium with playwright")
        if not Path("/usr/bin/chromium").exists():
            pytest.skip("the GUI bench needs Debian's chromium")
    if script == "train.py":
        pytest.importorskip("trl", reason="the [train] extra is not installed")


@pytest.mark.parametrize("script", sorted(p.name for p in BENCH.glob("*.py")))
def test_bench_runs_with_smoke(script, tmp_path):
    """The bench exits 0 with ``--smoke`` and prints its summary line (the last line where it is documented so)."""
    _needs(script)
    pattern, last, extra = SUMMARY.get(script, (r".+", True, ()))
    args = [a.replace("{tmp}", str(tmp_path / "out")) for a in extra]
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep),
    }
    env["OMP_NUM_THREADS"] = "1"
    proc = subprocess.run(
        [sys.executable, str(BENCH / script), "--smoke", *args],
        cwd=tmp_path,  # whatever a bench writes by default (runs/...) lands here, not in the checkout
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    tail = (proc.stdout + proc.stderr)[-3000:]
    assert proc.returncode == 0, f"{script} --smoke exited {proc.returncode}:\n{tail}"
    lines = [ln for ln in proc.stdout.splitlines() if ln.strip()]
    assert lines, f"{script} printed nothing:\n{tail}"
    if last:
        assert re.match(pattern, lines[-1].strip()), f"last line of {script}: {lines[-1]!r}\n{tail}"
    else:
        assert any(re.match(pattern, ln.strip()) for ln in lines), f"{script}: no line like {pattern!r}\n{tail}"
