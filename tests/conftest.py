"""Shared test setup: the environment waa needs, set before anything imports mujoco."""

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
# a handler or episode-loop bug re-raises instead of being reported as a refusal or a failed episode
os.environ.setdefault("WAA_STRICT", "1")

import waa  # noqa: E402,F401  (configures MUJOCO_GL and LIBERO_CONFIG_PATH)
