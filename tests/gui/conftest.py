"""Fixtures of the GUI tests: Debian's chromium driven by playwright, a served GUI session, helpers."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

ARTIFACTS = Path("runs/test-artifacts/gui")
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"


@pytest.fixture(scope="module")
def browser():
    """One headless chromium per test module (the Debian package; playwright downloads nothing)."""
    sync_api = pytest.importorskip("playwright.sync_api")
    if not Path(CHROMIUM).exists():
        pytest.skip("Debian chromium is not installed (scripts/setup.sh installs it with the dev extra)")
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox", "--disable-gpu"])
        yield b
        b.close()


def open_page(browser, url: str):
    """A page at ``url`` with its console errors collected in ``page.errors``."""
    page = browser.new_page(viewport={"width": 1500, "height": 1050})
    page.errors = []
    page.on("pageerror", lambda e: page.errors.append(str(e)))
    page.goto(url)
    return page


def wait_turn(page, turn: int, timeout_ms: float = 120_000) -> dict:
    """Wait until the page shows turn ``turn`` awaiting a call; the view it shows."""
    page.wait_for_function(
        f"window.waa && waa.view && waa.view.turn >= {turn} && waa.awaiting && waa.frames > 0", timeout=timeout_ms
    )
    return page.evaluate("waa.view")


def episode_over(session):
    """The session's result once its episode thread (and any continuation) has ended; the bound only guards a hang."""
    result = session.wait(60)
    assert not session.running, "the GUI episode thread did not end"
    return result


def panel(view: dict, name: str) -> dict:
    return next(p for p in view["calibration"]["panels"] if p["name"] == name)


def red_pixels(page, view: dict, name: str) -> np.ndarray:
    """Canvas pixels ``(x, y)`` of the red cube in panel ``name``, read from the image the page shows."""
    from io import BytesIO

    from PIL import Image

    png = page.locator("#canvas").screenshot()
    img = np.asarray(Image.open(BytesIO(png)).convert("RGB")).astype(int)
    x0, y0, w, h = panel(view, name)["rect"]
    sub = img[y0 : y0 + h, x0 : x0 + w]
    r, g, b = sub[..., 0], sub[..., 1], sub[..., 2]
    red = (r > 40) & (r > 2.2 * g) & (r > 2 * b)
    rows, cols = np.nonzero(red)
    return np.column_stack([cols + x0 + 0.5, rows + y0 + 0.5])


def canvas_to_page(page, xy) -> tuple[float, float]:
    """Viewport coordinates of Canvas pixel ``xy`` (the Canvas is shown at full resolution), scrolled into view."""
    page.evaluate("window.scrollTo(0, 0)")
    box = page.locator("#overlay").bounding_box()
    return box["x"] + float(xy[0]), box["y"] + float(xy[1])


def drag(page, a, b, steps: int = 8) -> None:
    """Press at Canvas pixel ``a``, move to ``b`` in steps, release."""
    page.mouse.move(*canvas_to_page(page, a))
    page.mouse.down()
    for k in range(1, steps + 1):
        t = k / steps
        page.mouse.move(*canvas_to_page(page, (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))))
    page.mouse.up()


def tcp_pixel(view: dict, name: str) -> np.ndarray:
    """Canvas pixel of the finger-pad midpoint in panel ``name`` (through its calibration)."""
    from waa.world.camera import Camera

    p = panel(view, name)
    uv, _ = Camera.from_dict(p["camera"]).project(np.asarray(view["tcp"]))
    return np.asarray(uv).reshape(-1)[:2] + p["rect"][:2]


def lift_drag(page, view: dict) -> dict:
    """Drag straight up from the finger pads to near the top of a Contact view (clamped to 8 cm) and send it.

    Tries Contact Front, then Contact Side (the finger pads may sit at the top edge of one view, or a
    view may look nearly straight down): the preview answered for the drag that was sent.
    """
    tried = {}
    for name in ("contact_front", "contact_side"):
        start = tcp_pixel(view, name)
        x0, y0, w, h = panel(view, name)["rect"]
        end = (start[0], max(y0 + 3, start[1] - 150))
        if not (x0 <= start[0] < x0 + w and y0 <= start[1] < y0 + h) or start[1] - end[1] < 20:
            tried[name] = f"finger pads at {start.round(1).tolist()}, panel {[x0, y0, w, h]}: no room to drag up"
            continue
        drag(page, start, end)
        page.wait_for_function("waa.staged && waa.preview && waa.preview.id === waa.previewId", timeout=60_000)
        preview = page.evaluate("waa.preview")
        if preview["ok"]:
            page.keyboard.press("Enter")
            return preview
        tried[name] = preview["error"]
    raise AssertionError(f"no Contact view accepts a vertical lift: {tried}")
