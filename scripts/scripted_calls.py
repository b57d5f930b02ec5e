"""Record, or compare, the scripted expert's tool calls on a fixed set of episodes.

Run from a worktree with ``PYTHONPATH=.`` (its ``waa`` is imported): ``python scripts/scripted_calls.py
record OUT.json [all|paths]`` runs each episode of :data:`EPISODES` (with ``all``: of :func:`all_episodes`;
with ``paths``: of :data:`PATHS`) in a fresh process and writes, per episode, the calls (tool name and
arguments, in order), each call's ``ok`` and the episode's success. ``python scripts/scripted_calls.py
compare A.json B.json`` says, episode by episode, whether the two recordings made the same calls with
the same results. It shows that a change to feedback wording leaves the expert's behaviour as it was.
"""

from __future__ import annotations

import json
import multiprocessing as mp
import sys
import tempfile
import time
from pathlib import Path

#: (task, init): robosuite lift / stack / restack at two inits, LIBERO-Pro tasks of every family at one.
EPISODES: list[tuple[str, int]] = [
    *[(f"robosuite/{t}", i) for t in ("lift", "stack", "restack") for i in (0, 1)],
    ("libero_pro/object_swap/3", 3),
    ("libero_pro/object_task/4", 3),
    ("libero_pro/goal_swap/0", 3),
    ("libero_pro/goal_swap/3", 3),
    ("libero_pro/goal_swap/7", 3),
    ("libero_pro/goal_task/2", 3),
    ("libero_pro/spatial_swap/0", 3),
    ("libero_pro/spatial_task/4", 3),
]

#: Scenes where the expert reads refusals: drawers blocked by a bowl, hooks, hinges, a held object lifted
#: part way, bowls lowered onto bowls, a bottle laid along a rack, a frying pan the scene names otherwise.
PATHS: list[tuple[str, int]] = [
    ("libero/90/0", 4),
    ("libero/90/5", 9),
    ("libero/90/16", 2),
    ("libero/90/18", 0),
    ("libero/90/21", 1),
    ("libero/90/22", 2),
    ("libero/90/27", 1),
    ("libero/90/33", 2),
    ("libero/90/35", 2),
    ("libero/90/41", 0),
    ("libero_pro/goal_task/0", 12),
    ("libero_pro/goal_swap/0", 15),
    ("libero_pro/goal_task/4", 6),
    ("libero_pro/goal_swap/3", 0),
]


def _facts(data: dict) -> dict:
    """What a feedback's data says the expert branches on (recorded to see which paths ran, not compared)."""
    feas = data.get("feasibility") if isinstance(data.get("feasibility"), dict) else {}
    names = feas.get("privileged_sim") or {}
    out = {k: feas.get(k) for k in ("reason", "stage", "collides_after_pct", "out_of_reach") if feas.get(k)}
    if names.get("contacts"):
        out["contacts"] = len(names["contacts"])
    if data.get("rests"):
        out["rests"] = True
    if (data.get("privileged_sim") or {}).get("candidates"):
        out["candidates"] = True
    return out


def all_episodes() -> list[tuple[str, int]]:
    """Robosuite lift / stack / restack at two inits and every LIBERO-Pro task of the six splits at init 3."""
    from waa.world import all_tasks

    splits = [f"libero_pro/{k}_{p}" for k in ("object", "goal", "spatial") for p in ("swap", "task")]
    return EPISODES[:6] + [(t.name, 3) for s in splits for t in all_tasks(s)]


def _episode(job: tuple[str, int]) -> dict:
    task, init = job
    import waa  # noqa: F401
    from waa.agents.pilot import make_pilot
    from waa.episode.loop import run_task

    t = time.monotonic()
    with tempfile.TemporaryDirectory() as out:
        try:
            r = run_task(task, init, make_pilot("scripted"), out)
            success, reason = bool(r.success), r.failure_reason or ""
        except Exception as e:  # a crash is a result too: it must match as well
            success, reason = False, f"crash: {type(e).__name__}: {e}"
        calls = []
        turns = Path(out) / "turns.jsonl"
        for line in turns.read_text().splitlines() if turns.exists() else []:
            rec = json.loads(line)
            call, fb = rec.get("call") or {}, rec.get("feedback") or {}
            facts = _facts(fb.get("data") or {})
            calls.append(
                {"name": call.get("name"), "arguments": call.get("arguments"), "ok": fb.get("ok"), "facts": facts}
            )
    return {
        "task": task,
        "init": init,
        "success": success,
        "reason": reason,
        "calls": calls,
        "wall_s": round(time.monotonic() - t, 1),
    }


def record(path: str, which: str = "") -> None:
    rows = []
    episodes = {"all": all_episodes, "paths": lambda: PATHS}.get(which, lambda: EPISODES)()
    with mp.get_context("spawn").Pool(1, maxtasksperchild=1) as pool:
        for r in pool.imap(_episode, episodes):
            rows.append(r)
            print(
                f"{r['task']} init {r['init']}: success={r['success']} {len(r['calls'])} calls "
                f"{r['wall_s']:.0f} s {r['reason'][:80]}",
                flush=True,
            )
    Path(path).write_text(json.dumps(rows, indent=1))


def compare(a: str, b: str) -> int:
    ra = {(r["task"], r["init"]): r for r in json.loads(Path(a).read_text())}
    rb = {(r["task"], r["init"]): r for r in json.loads(Path(b).read_text())}
    differ = 0
    for key in ra.keys() | rb.keys():
        x, y = ra.get(key), rb.get(key)
        if x is None or y is None:
            print(f"{key}: only in one recording")
            differ += 1
            continue
        calls = [[(c["name"], c["arguments"]) for c in r["calls"]] for r in (x, y)]
        same_calls = calls[0] == calls[1]
        same_ok = [c["ok"] for c in x["calls"]] == [c["ok"] for c in y["calls"]]
        same = same_calls and same_ok and x["success"] == y["success"]
        differ += not same
        print(
            f"{key[0]} init {key[1]}: {len(x['calls'])}/{len(y['calls'])} calls, success {x['success']}/"
            f"{y['success']}: calls {'identical' if same_calls else 'DIFFER'}, results "
            f"{'identical' if same_ok else 'DIFFER'}"
        )
    print(f"{len(ra)} episodes, {differ} differ")
    return 1 if differ else 0


if __name__ == "__main__":
    if len(sys.argv) in (3, 4) and sys.argv[1] == "record":
        record(*sys.argv[2:])
    elif len(sys.argv) == 4 and sys.argv[1] == "compare":
        sys.exit(compare(sys.argv[2], sys.argv[3]))
    else:
        sys.exit(__doc__)
