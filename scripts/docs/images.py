"""Re-make the documentation's images (docs/images/), small: palette PNGs.

    python scripts/docs/images.py canvases     # three Canvases, rendered by the waa command (simulator, ~1 min)
    python scripts/docs/images.py gui [DIR]    # two Canvas-GUI screenshots from the browser tests' artifacts
                                               # (DIR, default runs/test-artifacts/gui, written by tests/gui)

Not run by the documentation build (it needs the simulator, or the browser tests' output); the images
it writes are committed.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

from PIL import Image

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "docs" / "images"

#: image name -> the waa command that renders it (``{out}``: a temporary PNG / episode folder).
CANVASES = {
    "canvas_lift_preview.png": ["canvas", "robosuite/lift", "--preview", "--out", "{out}"],
    "canvas_libero_spatial_swap_0.png": ["canvas", "libero_pro/spatial_swap/0", "--out", "{out}"],
    "canvas_lift_grasped.png": ["run", "robosuite/lift", "--out", "{out}"],  # its last turn's Canvas
}
#: committed name -> browser-test artifact (tests/gui/test_page.py, tests/gui/test_branch.py)
GUI = {"gui_grasp_preview.png": "04_grasp_ghost.png", "gui_branch_scrub.png": "10_scrub.png"}


def small_png(img: Image.Image, dest: Path, colors: int, width: int | None = None) -> None:
    img = img.convert("RGB")
    if width and img.width > width:
        img = img.resize((width, round(img.height * width / img.width)), Image.Resampling.LANCZOS)
    img.quantize(colors=colors, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE).save(dest, optimize=True)
    print(f"{dest.relative_to(ROOT)}: {img.width}x{img.height}, {dest.stat().st_size // 1024} kB")


def canvases() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        for name, args in CANVASES.items():
            out = Path(tmp) / (name if args[0] == "canvas" else Path(name).stem)
            cmd = [sys.executable, "-m", "waa.cli", *(a.format(out=out) for a in args)]
            subprocess.run(cmd, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
            src = out if args[0] == "canvas" else sorted((out / "canvas").glob("turn_*.png"))[-1]
            small_png(Image.open(src), OUT / name, colors=64)


def gui(folder: Path) -> None:
    for name, artifact in GUI.items():
        small_png(Image.open(folder / artifact), OUT / name, colors=128, width=1100)


def main(argv: list[str]) -> int:
    OUT.mkdir(parents=True, exist_ok=True)
    if argv[:1] == ["canvases"]:
        canvases()
    elif argv[:1] == ["gui"]:
        gui(Path(argv[1]) if len(argv) > 1 else ROOT / "runs" / "test-artifacts" / "gui")
    else:
        print(__doc__)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
