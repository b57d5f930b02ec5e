"""Render the results pages from the stored results files in ``results/``: no figure on them is typed.

Each ``results/*.json`` holds one family of measurements: ``title``, ``about``, where the data came from
(``extracted_from``), ``runs`` (one entry per measured run with its provenance: ``commit`` measured,
``recorded_in`` — the commit that first recorded it —, ``date``, ``command``, ``how``, ``machine``) and
the measured values, each naming its run. Totals, rates and means are computed here from the rows.

    python scripts/docs/results_pages.py --out DIR    # write the pages under DIR/results/
    python scripts/docs/results_pages.py --check      # only check the files (provenance, run names)
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "results"
PROVENANCE = ("commit", "recorded_in", "date", "command", "how", "machine")


class ResultsError(ValueError):
    """A results file that cannot be rendered honestly (a missing provenance field, an unknown run)."""


def load(path: Path) -> dict:
    doc = json.loads(path.read_text(encoding="utf-8"))
    name = path.name
    for key in ("title", "about", "extracted_from", "runs"):
        if not doc.get(key):
            raise ResultsError(f"{name}: missing {key!r}")
    for run, prov in doc["runs"].items():
        missing = [k for k in PROVENANCE if not prov.get(k)]
        if missing:
            raise ResultsError(f"{name}: run {run!r} lacks {', '.join(missing)}")
    for key, rows in doc.items():
        if isinstance(rows, list):
            for i, row in enumerate(rows):
                if isinstance(row, dict) and row.get("run") not in doc["runs"]:
                    raise ResultsError(
                        f"{name}: {key}[{i}] names run {row.get('run')!r}, not one of {list(doc['runs'])}"
                    )
    return doc


def _table(header: list[str], rows: list[list]) -> list[str]:
    from mdtable import table

    return table(header, rows)


def _provenance(doc: dict, source: str) -> list[str]:
    out = [
        f"**Provenance.** Data: `results/{source}`, extracted from {doc['extracted_from']}. "
        "*commit*: the code measured; *recorded in*: the commit that first wrote the figures down.",
        "",
    ]
    for run, p in doc["runs"].items():
        note = f" {p['note']}." if p.get("note") else ""
        out.append(
            f"- **{run}**: commit `{p['commit']}` (recorded in `{p['recorded_in']}`), {p['date']}; "
            f"`{p['command']}`; {p['how']}; {p['machine']}.{note}"
        )
    return [*out, ""]


def _rate(s: int, n: int) -> str:
    return f"{s}/{n} ({100 * s / n:.0f} %)" if n else "-"


def _libero_pro(doc: dict) -> list[str]:
    runs = list(doc["runs"])
    splits = list(dict.fromkeys(r["split"] for r in doc["rows"]))
    cell = {(r["run"], r["split"]): r for r in doc["rows"]}
    rows, tot = [], defaultdict(lambda: [0, 0])
    for sp in splits:
        line = [f"`{sp}`"]
        for run in runs:
            r = cell.get((run, sp))
            if r is None:
                line.append("")
                continue
            tot[run][0] += r["success"]
            tot[run][1] += r["episodes"]
            turns = f" · {r['mean_turns']:.1f} t" if r.get("mean_turns") is not None else ""
            line.append(f"{r['success']}/{r['episodes']}{turns}")
        rows.append(line)
    rows.append(["**LIBERO-Pro**"] + [f"**{_rate(*tot[run])}**" for run in runs])
    header = ["split"] + [f"set {run} ({doc['runs'][run]['inits']}) @ `{doc['runs'][run]['commit']}`" for run in runs]
    return ["Successes per split (and mean turns of the episodes, where recorded).", "", *_table(header, rows)]


def _per_task(doc: dict) -> list[str]:
    runs = list(doc["runs"])
    rows = []
    for r in doc["rows"]:
        turns = f" · {r['mean_turns']:.1f} t" if r.get("mean_turns") is not None else ""
        rows.append([f"`{r['task']}`", r["run"], f"{r['success']}/{r['episodes']}{turns}"])
    s = sum(r["success"] for r in doc["rows"])
    n = sum(r["episodes"] for r in doc["rows"])
    rows.append(["**all**", ", ".join(runs), f"**{_rate(s, n)}**"])
    return ["Successes per task (and mean turns).", "", *_table(["task", "run", "successes"], rows)]


def _libero90(doc: dict) -> list[str]:
    runs = list(doc["runs"])
    by_task: dict[str, dict] = defaultdict(dict)
    instr = {}
    for r in doc["rows"]:
        by_task[r["task"]][r["run"]] = r
        instr[r["task"]] = r["instruction"]
    totals = {run: [0, 0] for run in runs}
    rows, failures = [], []
    for task, cells in by_task.items():
        line = [f"`{task}`", instr[task]]
        for run in runs:
            r = cells.get(run)
            if r is None:
                line.append("")
                continue
            totals[run][0] += bool(r["success"])
            totals[run][1] += 1
            line.append(f"{'ok' if r['success'] else '**FAIL**'} ({r['turns']} t)")
            if not r["success"] and r.get("note"):
                failures.append((run, task, r["note"]))
        rows.append(line)
    rows.append(["**all**", ""] + [f"**{_rate(*totals[run])}**" for run in runs])
    mean = {}
    for run in runs:
        ok = [r["turns"] for c in by_task.values() if (r := c.get(run)) and r["success"]]
        mean[run] = f"{sum(ok) / len(ok):.1f}" if ok else "-"
    out = [
        "Totals: "
        + "; ".join(
            f"**{run}** @ `{doc['runs'][run]['commit']}`: {_rate(*totals[run])}, "
            f"successful episodes took {mean[run]} turns on average"
            for run in runs
        )
        + ".",
        "",
        *_table(["task", "instruction"] + [f"{run} @ `{doc['runs'][run]['commit']}`" for run in runs], rows),
    ]
    if failures:
        out += ["### Failures and their causes", ""]
        out += [f"- **{run}**, `{task}`: {note}" for run, task, note in failures]
        out.append("")
    return out


def _turn_speed(doc: dict) -> list[str]:
    runs = list(doc["runs"])
    cv = defaultdict(dict)
    target = {}
    for r in doc["canvas_ms"]:
        cv[r["source"]][r["run"]] = f"{r['median']} ({r['min']}-{r['max']})"
        target[r["source"]] = r.get("target")
    rows = [
        [src] + [cells.get(run, "") for run in runs] + [f"<= {target[src]}" if target[src] else ""]
        for src, cells in cv.items()
    ]
    header = ["Canvas, ms: median (range)"] + [f"{run} @ `{doc['runs'][run]['commit']}`" for run in runs] + ["target"]
    turn_rows = [
        [r["run"], f"`{doc['runs'][r['run']]['commit']}`", r["query"], r["proposal"], r["execution"], r["canvas"]]
        for r in doc["turn_ms"]
    ]
    return [
        *_table(header, rows),
        "Median harness milliseconds per turn, one row per `bench/turn.py` run:",
        "",
        *_table(["run", "commit", "query", "proposal", "execution", "Canvas"], turn_rows),
    ]


def _generic(doc: dict) -> list[str]:
    out = []
    for run in doc["runs"]:
        rows = [[r["measure"], r["value"], r["unit"]] for r in doc["rows"] if r["run"] == run]
        if rows:
            out += [
                f"### {run} (`{doc['runs'][run]['commit']}`, {doc['runs'][run]['date']})",
                "",
                doc["runs"][run]["how"] + ".",
                "",
                *_table(["measure", "value", "unit"], rows),
            ]
    return out


#: results file -> (page, section renderer); a file not named here is rendered by the generic renderer.
RENDERERS: dict[str, tuple[str, Callable[[dict], list[str]]]] = {
    "scripted_libero_pro.json": ("results/scripted-expert.md", _libero_pro),
    "scripted_robosuite.json": ("results/scripted-expert.md", _per_task),
    "scripted_libero90.json": ("results/scripted-expert.md", _libero90),
    "turn_speed.json": ("results/speed-and-costs.md", _turn_speed),
    "canvas_resolution.json": ("results/speed-and-costs.md", _generic),
    "panel_size.json": ("results/speed-and-costs.md", _generic),
    "costs.json": ("results/speed-and-costs.md", _generic),
}

PAGE_TITLES = {
    "results/scripted-expert.md": (
        "Scripted expert",
        "The deterministic scripted pilot (the offline default, the test driver and the demonstrator of "
        "skill evolution and distillation) on fresh init states it was never tuned on. It uses the "
        "privileged `sim` grounding and point clouds, so these are a harness ceiling, not a model's result.",
    ),
    "results/speed-and-costs.md": (
        "Speed and costs",
        "What the harness costs per Canvas and per turn, and what the GUI, training and export cost, as the "
        "benches print them.",
    ),
}

INDEX = "results/index.md"


def render(results_dir: Path = RESULTS) -> dict[str, str]:
    """Page path (under docs/) -> Markdown, for every results file and the index."""
    order = list(RENDERERS)
    files = sorted(
        results_dir.glob("*.json"), key=lambda f: (order.index(f.name) if f.name in order else len(order), f.name)
    )
    if not files:
        raise ResultsError(f"no results files in {results_dir}")
    pages: dict[str, list[str]] = {}
    index = [
        "# Results",
        "",
        "<!-- Generated by scripts/docs/results_pages.py from results/*.json. Do not edit: change the data. -->",
        "",
        "Every figure on these pages is rendered from a results file in `results/` (the measured values, "
        "each with the commit, date and command that produced it); totals and rates are computed when the "
        "site is built. To add a measurement, add or extend a results file — never a table in a page.",
        "",
    ]
    rows = []
    for path in files:
        doc = load(path)
        page, fn = RENDERERS.get(path.name, (f"results/{path.stem.replace('_', '-')}.md", _generic))
        title, intro = PAGE_TITLES.get(page, (doc["title"], ""))
        if page not in pages:
            pages[page] = [
                f"# {title}",
                "",
                "<!-- Generated by scripts/docs/results_pages.py from results/*.json. Do not edit. -->",
                "",
                intro,
                "",
            ]
        pages[page] += [f"## {doc['title']}", "", doc["about"], "", *fn(doc), *_provenance(doc, path.name), ""]
        dates = sorted({p["date"] for p in doc["runs"].values()})
        commits = ", ".join(dict.fromkeys(f"`{p['commit']}`" for p in doc["runs"].values()))
        rows.append(
            [
                f"[{doc['title']}]({Path(page).name}#{_slug(doc['title'])})",
                f"`results/{path.name}`",
                len(doc["runs"]),
                commits,
                " - ".join([dates[0], dates[-1]] if len(dates) > 1 else dates),
            ]
        )
    index += _table(["measurement", "file", "runs", "commits", "dates"], rows)
    out = {INDEX: "\n".join(index).rstrip() + "\n"}
    out.update({p: "\n".join(lines).rstrip() + "\n" for p, lines in pages.items()})
    return out


def _slug(title: str) -> str:
    """The anchor Python-Markdown's toc gives a heading (its default slugify)."""
    import re
    import unicodedata

    value = unicodedata.normalize("NFKD", title).encode("ascii", "ignore").decode("ascii")
    value = re.sub(r"[^\w\s-]", "", value).strip().lower()
    return re.sub(r"[-\s]+", "-", value)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, help="docs folder to write results/*.md into")
    ap.add_argument("--check", action="store_true", help="only load and check the results files")
    a = ap.parse_args(argv)
    try:
        pages = render()
    except (ResultsError, ValueError, KeyError) as e:
        print(f"results: error: {e}", file=sys.stderr)
        return 2
    if a.check:
        print(f"{len(list(RESULTS.glob('*.json')))} results files, {len(pages)} pages: ok")
        return 0
    for page, text in pages.items():
        if a.out:
            (a.out / page).parent.mkdir(parents=True, exist_ok=True)
            (a.out / page).write_text(text, encoding="utf-8")
        else:
            sys.stdout.write(f"===== {page}\n{text}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
