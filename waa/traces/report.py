"""A self-contained HTML report of one episode: header, then per turn Canvas, call and feedback.

Images are referenced by their path relative to the episode folder (the report lives in the
folder, so copying the folder keeps it working) or, with ``embed_images=True``, inlined as
base64 so the HTML file alone is enough. No scripts, no external resources.
"""

from __future__ import annotations

import base64
import html
import json
from pathlib import Path
from typing import Any

from waa.traces.errors import RecordedDataError
from waa.traces.reader import EpisodeTrace
from waa.traces.records import TurnRecord

REPORT_FILE = "report.html"

_CSS = """
body{font-family:system-ui,sans-serif;margin:1.5em;max-width:1400px;color:#222}
table.h td{padding:2px 10px 2px 0;vertical-align:top} table.h td:first-child{color:#666}
.ok{color:#0a6b2c;font-weight:600}.bad{color:#b00020;font-weight:600}.priv{background:#ffe1a8;padding:0 4px}
section.turn{border-top:1px solid #ccc;padding:.6em 0;display:flex;gap:1.2em;flex-wrap:wrap}
section.turn img{max-width:760px;width:100%;border:1px solid #ddd}
.side{flex:1;min-width:320px}
code,pre{background:#f4f4f4;padding:2px 4px;white-space:pre-wrap;word-break:break-word}
.tag{color:#666;font-size:.9em}
"""


def _e(x: Any) -> str:
    return html.escape(str(x), quote=True)


def _verdict(v: bool | None) -> str:
    if v is None:
        return '<span class="tag">unknown</span>'
    return '<span class="ok">success</span>' if v else '<span class="bad">failure</span>'


def call_text(call: dict[str, Any]) -> str:
    """``name(arg=value, ...)`` with JSON values, as the pilot called it."""
    args = call.get("arguments") or {}
    if not args and call.get("error") and call.get("raw_arguments"):
        raw = call["raw_arguments"]
        return f"{call.get('name')}({raw if isinstance(raw, str) else json.dumps(raw)})"
    inner = ", ".join(f"{k}={json.dumps(v, ensure_ascii=False)}" for k, v in args.items())
    return f"{call.get('name')}({inner})"


def _header(trace: EpisodeTrace) -> str:
    ep = trace.episode
    out = ep.get("outcome") or {}
    backends = []
    for b in ep.get("backends", []):
        priv = ' <span class="priv">privileged</span>' if b.get("privileged") else ""
        backends.append(f"{_e(b.get('role'))}: {_e(b.get('name'))}{priv}")
    pilot = ep.get("pilot") or {}
    timings = ep.get("timings") or {}
    rows = [
        ("task", f"{_e(ep.get('task'))} (init {_e(ep.get('init_index'))})"),
        ("instruction", _e(ep.get("instruction"))),
        ("outcome (benchmark)", _verdict(out.get("success"))),
        ("agent's claim", _verdict(out.get("agent_success")) if "agent_success" in out else "—"),
        ("ended by", _e(out.get("terminated_by") or "—") + f' <span class="tag">[{_e(trace.status)}]</span>'),
        ("failure reason", _e(ep.get("failure_reason") or "—")),
        ("pilot", _e(", ".join(f"{k}={v}" for k, v in pilot.items()))),
        ("backends", "<br>".join(backends) or "—"),
        (
            "turns",
            f"{len(trace)} readable" + (f" ({len(trace.problems)} problems)" if trace.problems else ""),
        ),
        ("wall time", f"{_e(timings.get('wall_s', '—'))} s"),
        ("usage", _e(json.dumps(ep.get("usage") or {}))),
    ]
    body = "".join(f"<tr><td>{k}</td><td>{v}</td></tr>" for k, v in rows)
    return f"<h1>{_e(ep.get('task'))} — {_verdict(out.get('success'))}</h1><table class='h'>{body}</table>"


def _image_src(trace: EpisodeTrace, turn: TurnRecord, embed: bool) -> tuple[str | None, str]:
    """``(src, note)``: the Canvas as a relative path or a data URL, or ``None`` with why it is not shown."""
    if not turn.canvas:
        return None, "(no Canvas)"
    try:
        if embed:
            data = trace.files.image_bytes(turn.canvas, f"Canvas of turn {turn.turn}")
            return "data:image/png;base64," + base64.b64encode(data).decode("ascii"), ""
        trace.canvas_path(turn)
    except RecordedDataError as e:  # a refused path or a broken image: the rest of the report still renders
        return None, f"(Canvas not shown: {e})"
    return turn.canvas, ""


def _turn(trace: EpisodeTrace, t: TurnRecord, embed: bool) -> str:
    fb = t.feedback or {}
    src, note = _image_src(trace, t, embed)
    img = f'<img src="{_e(src)}" alt="Canvas of turn {t.turn}">' if src else f'<p class="tag">{_e(note)}</p>'
    status = '<span class="ok">ok</span>' if fb.get("ok") else '<span class="bad">failed</span>'
    moved = " · robot moved" if fb.get("moved_robot") else ""
    timing = ", ".join(f"{k} {v:.2f}" for k, v in t.timing.items())
    parts = [
        f"<h2>Turn {t.turn} — {_e(t.call.get('name'))} <span class='tag'>({_e(t.call.get('class'))})</span></h2>",
        f"<p><code class='call'>{_e(call_text(t.call))}</code></p>",
        f"<p class='feedback'>{status}{moved}: {_e(fb.get('message', ''))}</p>",
    ]
    if t.pilot_output:
        parts.append(f"<pre>{_e(t.pilot_output)}</pre>")
    if t.skill_guidance:
        parts.append(f"<p><b>skill guidance</b>: {_e(t.skill_guidance)}</p>")
    if timing:
        parts.append(f"<p class='tag'>timing (s): {_e(timing)}</p>")
    parts.append(f"<details><summary>prompt</summary><pre>{_e(t.prompt)}</pre></details>")
    return f"<section class='turn' id='turn-{t.turn}'>{img}<div class='side'>{''.join(parts)}</div></section>"


def render_report(trace: EpisodeTrace, embed_images: bool = False) -> str:
    """The report as an HTML string (image paths relative to the episode folder unless embedded)."""
    title = _e(f"waa episode — {trace.episode.get('task')}")
    turns = "".join(_turn(trace, t, embed_images) for t in trace)
    return (
        f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>{title}</title>"
        f"<style>{_CSS}</style></head><body>{_header(trace)}{turns}</body></html>\n"
    )


def write_report(trace: EpisodeTrace | str | Path, out: str | Path | None = None, embed_images: bool = False) -> Path:
    """Write ``report.html`` into the episode folder (or to ``out``; then images are embedded).

    Returns:
        The path written.
    """
    if not isinstance(trace, EpisodeTrace):
        trace = EpisodeTrace.open(trace)
    path = Path(out) if out is not None else trace.folder / REPORT_FILE
    # Relative image paths only resolve from inside the folder.
    embed = embed_images or path.resolve().parent != trace.folder.resolve()
    path.write_text(render_report(trace, embed), encoding="utf-8")
    return path
