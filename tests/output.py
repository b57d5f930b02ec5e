"""A child process's output read as it comes: tests wait on what the process says, never on a clock.

Reads block; a process that never says it is bounded by the test's pytest-timeout, which names the test.
"""

from __future__ import annotations

import re
import subprocess


def read_until(proc: subprocess.Popen, pattern: str) -> list[str]:
    """Lines of ``proc``'s text stdout up to and including the first one matching ``pattern`` (``re.search``).

    Raises:
        AssertionError: When the process closes its output first (with its exit status and everything it said).
    """
    rx = re.compile(pattern)
    seen: list[str] = []
    for line in proc.stdout:
        seen.append(line)
        if rx.search(line):
            return seen
    raise AssertionError(f"the process ended (rc {proc.wait()}) without a line matching {pattern!r}:\n{''.join(seen)}")


def read_rest(proc: subprocess.Popen) -> str:
    """Everything else ``proc`` prints until it ends (after :func:`read_until`; ``communicate`` with a timeout
    would lose what the file object already buffered)."""
    rest = proc.stdout.read()
    proc.wait()
    return rest
