"""Benchmark of the Canvas-GUI: page load to first Canvas, and Canvas -> browser latency.

Run: ``.venv/bin/python bench/gui.py [--task robosuite/lift] [--loads 5] [--turns 8] [--smoke]``
(``--smoke``: one load and one turn, a check that it runs).

* load: a fresh page (new browser context, so nothing cached) from ``goto`` of the printed URL
  to the first Canvas decoded in it (the current turn's Canvas, already built by the harness);
  targets < 2 s.
* latency: for ``--turns`` person turns (a click in NOW each, sent straight to the session),
  from the moment the harness hands the turn's view to the GUI (before PNG encoding) to the
  moment the page has decoded that Canvas (its ``img.onload``, reported back with the page's
  clock; server and browser share this machine's clock); targets <= 100 ms.

The browser is Debian's chromium driven by playwright (headless).
"""

from __future__ import annotations

import argparse
import contextlib
import statistics
import tempfile
import time

import waa  # noqa: F401  (environment first)
from waa.gui.auth import new_token
from waa.gui.server import GuiServer
from waa.gui.session import GuiConfig, GuiSession


@contextlib.contextmanager
def stopwatch(out: list[float]):
    """Appends the seconds the block took to ``out``."""
    t = time.perf_counter()
    yield
    out.append(time.perf_counter() - t)


def _summary(xs: list[float], unit: str, scale: float) -> str:
    xs = sorted(x * scale for x in xs)
    p90 = xs[min(len(xs) - 1, int(round(0.9 * (len(xs) - 1))))]
    return f"median {statistics.median(xs):.0f} {unit}, p90 {p90:.0f} {unit}, max {xs[-1]:.0f} {unit} (n={len(xs)})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--task", default="robosuite/lift")
    ap.add_argument("--loads", type=int, default=5, help="fresh page loads")
    ap.add_argument("--turns", type=int, default=8, help="person turns whose Canvas latency is measured")
    ap.add_argument("--smoke", action="store_true", help="1 load, 1 turn (overrides --loads and --turns)")
    args = ap.parse_args()
    if args.smoke:
        args.loads, args.turns = 1, 1
    from playwright.sync_api import sync_playwright

    out = tempfile.mkdtemp(prefix="waa-bench-gui-")
    session = GuiSession(GuiConfig(task=args.task, out_root=out, runs_root=out))
    server = GuiServer(session, new_token()).start()
    session.start("human")
    while session.view is None and session.running:
        time.sleep(0.05)
    if session.view is None:
        raise SystemExit(f"the episode did not start: {session.error}")
    loads: list[float] = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=["--no-sandbox", "--disable-gpu"])
        for _ in range(args.loads):
            ctx = browser.new_context()
            page = ctx.new_page()
            with stopwatch(loads):
                page.goto(server.url)
                page.wait_for_function("window.waa && waa.frames > 0", polling=5)
            ctx.close()
        page = browser.new_page()
        page.goto(server.url)
        page.wait_for_function("window.waa && waa.frames > 0")
        x0, y0, w, h = session.view.canvas.panel("now").rect
        for k in range(args.turns):
            turn = session.view.turn
            x, y = x0 + w * (0.3 + 0.05 * k), y0 + h * 0.6
            session.submit("locate_point", {"query": f"spot {k} @ [{x:.0f}, {y:.0f}]"})
            page.wait_for_function(f"waa.view && waa.view.turn > {turn} && waa.awaiting", timeout=120_000)
            page.wait_for_function(f"waa.latencyMs.length >= {k + 1}")
        browser.close()
    latencies = [ms / 1000.0 for _, ms in session.latencies]
    session.stop()
    server.stop()
    size = session.view.canvas
    print(f"Canvas-GUI bench on {args.task}: Canvas {size.width}x{size.height} px, chromium headless")
    print(f"page load -> first Canvas: {_summary(loads, 'ms', 1000)}  (target < 2000 ms)")
    print(f"harness Canvas -> browser decoded: {_summary(latencies, 'ms', 1000)}  (target <= 100 ms)")


if __name__ == "__main__":
    main()
