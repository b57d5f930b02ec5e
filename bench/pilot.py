"""Scripted-pilot benchmark: success and cost per LIBERO-Pro split and robosuite task.

Each episode runs in a fresh process (the paper's protocol). Defaults: one episode per
task of each of the six LIBERO-Pro splits (task ``i`` at init ``(7 * i + 3) % 50``, so
layouts vary) and ten episodes each of lift / stack / restack (inits 0..9). ``--init-base B``
puts task ``i`` at init ``(B + i) % 50`` instead (the issue-16 measurement sets: B = 40 and
B = 25), ``--robosuite-first F`` starts the robosuite inits at F.

Run: ``.venv/bin/python bench/pilot.py [--suites ...] [--per-task N] [--init-base B] [--out runs/bench_pilot]``.
Prints a line per episode, then a Markdown table; writes ``results.csv`` and ``table.md``.
``--smoke`` runs one robosuite/lift episode (init 0) instead: a check that the script runs.
"""

from __future__ import annotations

import argparse
import csv
import json
import multiprocessing as mp
import statistics
import time
from pathlib import Path

SPLITS = [f"libero_pro/{k}_{p}" for k in ("object", "goal", "spatial") for p in ("swap", "task")]
ROBOSUITE = ["robosuite/lift", "robosuite/stack", "robosuite/restack"]


def _episode(job: tuple[str, int, str]) -> dict:
    task, init, out = job
    t = time.monotonic()
    try:
        import waa  # noqa: F401
        from waa.agents.pilot import make_pilot
        from waa.episode.loop import run_task

        r = run_task(task, init, make_pilot("scripted"), out)
        res = {"success": r.success, "turns": r.turns, "ops": r.physical_ops, "reason": r.failure_reason or ""}
    except Exception as e:  # a crashed episode is a failed episode, with its reason
        res = {"success": False, "turns": 0, "ops": 0, "reason": f"crash: {type(e).__name__}: {e}"}
    res["wall_s"] = time.monotonic() - t
    harness = []
    turns = Path(out) / "turns.jsonl"
    if turns.exists():
        for line in turns.read_text().splitlines():
            try:
                tim = json.loads(line).get("timing", {})
            except json.JSONDecodeError:
                continue
            harness.append(tim.get("observe_s", 0.0) + tim.get("tool_s", 0.0))
    res["harness_s_per_turn"] = statistics.mean(harness) if harness else float("nan")
    return {"task": task, "init": init, **res}


def jobs(
    suites: list[str],
    per_task: int,
    robosuite_n: int,
    out: Path,
    init_base: int | None = None,
    robosuite_first: int = 0,
) -> list[tuple[str, int, str]]:
    from waa.world import all_tasks

    js = []
    for s in suites:
        if s == "robosuite":
            for t in ROBOSUITE:
                inits = range(robosuite_first, robosuite_first + robosuite_n)
                js += [(t, i, str(out / t.replace("/", "_") / f"init_{i}")) for i in inits]
            continue
        for spec in all_tasks(s):
            for k in range(per_task):
                first = 7 * spec.index + 3 if init_base is None else init_base + spec.index
                init = (first + 11 * k) % spec.num_init_states
                js.append((spec.name, init, str(out / spec.name.replace("/", "_") / f"init_{init}")))
    return js


def group(task: str) -> str:
    return task if task.startswith("robosuite/") else task.rsplit("/", 1)[0]


def table(rows: list[dict]) -> str:
    groups: dict[str, list[dict]] = {}
    for r in rows:
        groups.setdefault(group(r["task"]), []).append(r)
    lines = [
        "| split / task | success | mean turns | mean physical ops | mean wall s | harness s / turn |",
        "|---|---|---|---|---|---|",
    ]
    for g, rs in groups.items():
        ok = sum(r["success"] for r in rs)
        lines.append(
            f"| {g} | {ok}/{len(rs)} | {statistics.mean(r['turns'] for r in rs):.1f} | "
            f"{statistics.mean(r['ops'] for r in rs):.1f} | {statistics.mean(r['wall_s'] for r in rs):.1f} | "
            f"{statistics.mean(r['harness_s_per_turn'] for r in rs):.2f} |"
        )
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--suites", nargs="*", default=[*SPLITS, "robosuite"])
    ap.add_argument("--per-task", type=int, default=1, help="episodes per LIBERO task")
    ap.add_argument("--robosuite-episodes", type=int, default=10)
    ap.add_argument("--init-base", type=int, default=None, help="task i at init (B + i) %% 50")
    ap.add_argument("--robosuite-first", type=int, default=0, help="first robosuite init")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--out", default="runs/bench_pilot")
    ap.add_argument("--smoke", action="store_true", help="one robosuite/lift episode (overrides the episode set)")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.smoke:
        todo = [("robosuite/lift", 0, str(out / "robosuite_lift" / "init_0"))]
    else:
        todo = jobs(args.suites, args.per_task, args.robosuite_episodes, out, args.init_base, args.robosuite_first)
    print(f"{len(todo)} episodes, {args.workers} worker(s), traces under {out}", flush=True)
    rows = []
    ctx = mp.get_context("spawn")
    with ctx.Pool(args.workers, maxtasksperchild=1) as pool:
        for i, r in enumerate(pool.imap(_episode, todo), 1):
            rows.append(r)
            rate = sum(x["success"] for x in rows) / len(rows)
            print(
                f"[{i}/{len(todo)}] {r['task']} init {r['init']}: {'OK  ' if r['success'] else 'FAIL'} "
                f"{r['turns']} turns {r['wall_s']:.0f} s  {r['reason'][:90]}  (running {rate:.0%})",
                flush=True,
            )
    with (out / "results.csv").open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    md = table(rows)
    (out / "table.md").write_text(md + "\n")
    print()
    print(md)
    fails = [r for r in rows if not r["success"]]
    if fails:
        print("\nfailures:")
        for r in fails:
            print(f"- {r['task']} init {r['init']}: {r['reason']}")


if __name__ == "__main__":
    main()
