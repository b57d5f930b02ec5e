"""What one Canvas costs a model request, per encoding: bytes on the wire and provider image tokens.

For real Canvases (a lift scene and a LIBERO-Pro scene, with a ghost, at the default and the paper's
panel size) each ``--image-format`` the model config offers is encoded as a request carries it
(base64 in a ``data:`` URL). Printed per Canvas: the bytes, the OpenAI and Gemini image tokens
(which depend on pixels, not on the encoding), and how far a lossy encoding moves the pixels: the
PSNR over the whole Canvas and the largest change on the Canvas's edges (labels, the ghost's outline,
Contact-view silhouettes: pixels whose gradient is in the top 5 %), which is what a model reads.

Run: ``.venv/bin/python bench/request_size.py [--tasks ...] [--smoke]`` (``--smoke``: lift at 128 px panels).
Last line: ``request bytes per Canvas (median): png N | jpeg N | webp N``.
"""

from __future__ import annotations

import argparse
import base64
import io
import statistics

import waa  # noqa: F401  (first: one BLAS thread, as the `waa` command runs)

# isort: split
import numpy as np
from context import gemini_image_tokens, openai_image_tokens
from PIL import Image

from waa.harness import Harness, HarnessConfig
from waa.models.client import encode_image
from waa.models.config import IMAGE_FORMATS, ModelConfig
from waa.workspace.builder import PANEL_SIZES, WorkspaceConfig
from waa.world import make_world


def _decode(url: str) -> np.ndarray:
    data = base64.b64decode(url.split(",", 1)[1])
    with Image.open(io.BytesIO(data)) as im:
        return np.asarray(im.convert("RGB"), dtype=np.float64)


def _edges(img: np.ndarray) -> np.ndarray:
    g = img.mean(axis=2)
    mag = np.abs(np.diff(g, axis=0, prepend=g[:1])) + np.abs(np.diff(g, axis=1, prepend=g[:, :1]))
    return mag >= np.percentile(mag, 95)


def canvases(tasks: list[str], sizes: list[int]) -> list[tuple[str, np.ndarray]]:
    out = []
    for task in tasks:
        world = make_world(task, 0)
        try:
            for size in sizes:
                h = Harness(world, HarnessConfig(workspace=WorkspaceConfig(panel_size=size)))
                h.build_canvas()
                ok = h.call("locate_point", {"query": "cube" if task.startswith("robosuite") else "bowl"})[1].ok
                if ok:  # a ghost on the Canvas, as on most turns
                    h.call("preview_pose", {"point_id": "point_1", "offset_xyz_m": [0, 0, 0.08]})
                out.append((f"{task} @{size}px", np.asarray(h.build_canvas().image)))
                h.close()
        finally:
            world.close()
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tasks", nargs="*", default=["robosuite/lift", "libero_pro/spatial_swap/0"])
    ap.add_argument("--quality", type=int, default=90, help="quality of the lossy formats (1-100)")
    ap.add_argument("--smoke", action="store_true", help="lift at 128 px panels: a check that it runs")
    a = ap.parse_args()
    sizes = [128] if a.smoke else [PANEL_SIZES["default"], PANEL_SIZES["paper"]]
    tasks = a.tasks[:1] if a.smoke else a.tasks
    sizes_by_format: dict[str, list[int]] = {f: [] for f in IMAGE_FORMATS}
    print(
        "| Canvas | px | OpenAI / Gemini tokens | " + " | ".join(f"{f} bytes (PSNR, edge max)" for f in IMAGE_FORMATS)
    )
    for name, img in canvases(tasks, sizes):
        h, w = img.shape[:2]
        cells, edges = [], _edges(img.astype(np.float64))
        for fmt in IMAGE_FORMATS:
            url = encode_image(img, ModelConfig(model="bench", image_format=fmt, image_quality=a.quality))
            sizes_by_format[fmt].append(len(url))
            back = _decode(url)
            err = np.abs(back - img)
            mse = float((err**2).mean())
            psnr = "lossless" if mse == 0 else f"{10 * np.log10(255**2 / mse):.1f} dB"
            cells.append(f"{len(url):,} ({psnr}, {err[edges].max():.0f})")
        tokens = f"{openai_image_tokens(w, h)} / {gemini_image_tokens(w, h)}"
        print(f"| {name} | {w}x{h} | {tokens} | " + " | ".join(cells) + " |")
    med = {f: int(statistics.median(v)) for f, v in sizes_by_format.items()}
    print("request bytes per Canvas (median): " + " | ".join(f"{f} {med[f]}" for f in IMAGE_FORMATS))


if __name__ == "__main__":
    main()
