"""Process environment the simulators need, set before mujoco / LIBERO are imported.

Users never set these by hand; an explicit value in the environment wins.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path


def project_cache_dir() -> Path:
    """``WAA_CACHE_DIR``, else ``.waa`` in the checkout (or the user cache when installed)."""
    if os.environ.get("WAA_CACHE_DIR"):
        return Path(os.environ["WAA_CACHE_DIR"])
    repo = Path(__file__).resolve().parent.parent
    if (repo / "pyproject.toml").is_file():
        return repo / ".waa"
    return Path.home() / ".cache" / "waa"


def configure_runtime() -> None:
    os.environ.setdefault("MUJOCO_GL", "egl")
    os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    # MuJoCo renders on Mesa's llvmpipe, which loads one LLVM; triton (torch's GPU kernel compiler,
    # pulled in by torchvision / transformers) bundles another, and importing it after a render
    # segfaults. Without an NVIDIA driver triton has nothing to compile for: torch is told it is absent.
    if not os.path.exists("/dev/nvidiactl"):
        sys.modules.setdefault("triton", None)
    libero_cfg = project_cache_dir() / "libero"
    os.environ.setdefault("LIBERO_CONFIG_PATH", str(libero_cfg))
    # robosuite warns on import unless a private macro file exists; its defaults are fine.
    import logging

    logging.getLogger("robosuite_logs").setLevel(logging.ERROR)
