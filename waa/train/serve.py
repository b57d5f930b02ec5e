"""A kept OpenAI-compatible server for a local model folder: ``transformers serve``, offline, on 127.0.0.1.

``transformers serve MODEL_DIR`` (the ``transformers[serving]`` extra) loads a local folder with
no hub access and answers ``/v1/chat/completions`` with images and tools; the ``openai`` pilot
talks to it like to any endpoint (``--base-url http://127.0.0.1:PORT/v1 --model MODEL_DIR``).
This module starts and stops it for tests and scripts; vLLM (``--enable-lora``) is the GPU server.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

from waa.train.errors import ServeError


def free_port() -> int:
    """A TCP port free on 127.0.0.1 right now."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _cli() -> list[str]:
    exe = Path(sys.executable).with_name("transformers")
    if exe.exists():
        return [str(exe)]
    found = shutil.which("transformers")
    if not found:
        raise ServeError("the `transformers` command is missing; install the [train] extra")
    return [found]


class LocalServer:
    """``transformers serve`` on one local model folder, as a context manager.

    Args:
        model: The model folder (``config.json`` and processor files inside).
        port: TCP port on 127.0.0.1 (a free one when omitted).
        device: ``cpu`` (default) or e.g. ``cuda:0``.
        startup_s: How long to wait for ``/health``.
        log: File receiving the server's output (a temporary file when omitted).
    """

    def __init__(
        self, model: str | Path, port: int | None = None, device: str = "cpu", startup_s: float = 300.0, log=None
    ) -> None:
        self.model = str(Path(model).resolve())
        if not (Path(self.model) / "config.json").is_file():
            raise ServeError(f"{model} is not a local model folder (no config.json)")
        self.port = port or free_port()
        self.device = device
        self.startup_s = startup_s
        self.log_path = Path(log) if log else Path(tempfile.mkstemp(prefix="waa_serve_", suffix=".log")[1])
        self._proc: subprocess.Popen | None = None
        self._cache = tempfile.TemporaryDirectory(prefix="waa_hf_cache_")

    @property
    def base_url(self) -> str:
        return f"http://127.0.0.1:{self.port}/v1"

    def start(self) -> LocalServer:
        """Start the server and wait until it answers ``/health``.

        Raises:
            ServeError: If it exits or does not answer in time (the message ends with its log).
        """
        env = dict(os.environ, HF_HUB_OFFLINE="1", TRANSFORMERS_OFFLINE="1", HF_HUB_CACHE=self._cache.name)
        env.setdefault("OMP_NUM_THREADS", "1")
        cmd = _cli() + ["serve", self.model, "--host", "127.0.0.1", "--port", str(self.port), "--device", self.device]
        with self.log_path.open("wb") as log:
            self._proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)
        deadline = time.monotonic() + self.startup_s
        while time.monotonic() < deadline:
            if self._proc.poll() is not None:
                raise ServeError(f"transformers serve exited with {self._proc.returncode}:\n{self._tail()}")
            try:
                # bandit B310 kept: a fixed http://127.0.0.1 URL of the server started above, no user-given scheme
                with urllib.request.urlopen(f"http://127.0.0.1:{self.port}/health", timeout=2) as r:  # nosec B310
                    if r.status == 200:
                        return self
            except OSError:
                time.sleep(0.5)
        self.stop()
        raise ServeError(f"transformers serve did not answer within {self.startup_s:.0f} s:\n{self._tail()}")

    def _tail(self, n: int = 2000) -> str:
        return self.log_path.read_text(encoding="utf-8", errors="replace")[-n:]

    def stop(self) -> None:
        """Stop the server (terminate, then kill after 10 s)."""
        if self._proc is not None and self._proc.poll() is None:
            self._proc.terminate()
            try:
                self._proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait()
        self._proc = None
        self._cache.cleanup()

    def __enter__(self) -> LocalServer:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()
