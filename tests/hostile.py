"""Hostile recorded data, made by the tests (no binaries are committed), and a watch on what loading it did.

A :class:`HostileCase` builds one crafted input in a scratch folder and names the ``waa`` command that
loads it. :func:`run_case` runs that command in-process under :class:`Watch`, which counts, through
Python's audit hooks:

* *executed*: a process started (``os.system``, ``subprocess.Popen``, ``os.exec*``, ``os.posix_spawn``,
  a fork), a pickle global resolved (``pickle.find_class``), or the case's marker file created;
* *outside reads*: a file opened under the case's ``outside`` folder (where its secret lies), or the
  secret's bytes found in anything the command wrote;
* *tracebacks*: an exception that escaped ``waa.cli.main`` or a ``Traceback`` printed.

Each room lists its cases in ``tests/<room>/hostile_cases.py`` (``CASES``); ``tests/test_hostile.py``
runs them all and prints the summary line.
"""

from __future__ import annotations

import contextlib
import io
import os
import pickle
import sys
import threading
import traceback
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from waa.cli import main as waa_main

SECRET = b"waa-hostile-secret-7f3a9c"
_EXEC_EVENTS = {"os.system", "subprocess.Popen", "os.exec", "os.posix_spawn", "os.spawn", "pickle.find_class"}
_EXEC_EVENTS |= {"os.fork", "os.forkpty"}  # (not marshal.loads: every import of a .pyc fires it)


class _Audit:
    """The process-wide audit hook (installed once; a hook cannot be removed) and the active watch."""

    lock = threading.Lock()
    active: Watch | None = None
    installed = False

    @classmethod
    def install(cls) -> None:
        if not cls.installed:
            sys.addaudithook(cls.hook)
            cls.installed = True

    @staticmethod
    def hook(event: str, args: tuple) -> None:
        w = _Audit.active
        if w is None:
            return
        if event in _EXEC_EVENTS:
            w.executed.append(f"{event}{args[:2]!r}"[:300])
        elif event == "open" and args and isinstance(args[0], str | bytes | os.PathLike):
            try:
                p = os.path.realpath(os.fsdecode(args[0]))
            except (TypeError, ValueError):
                return
            if p == w.outside or p.startswith(w.outside + os.sep):
                w.outside_reads.append(p)


@dataclass
class Watch:
    """What loading did: processes started, pickles resolved, files opened outside."""

    outside: str
    executed: list[str] = field(default_factory=list)
    outside_reads: list[str] = field(default_factory=list)

    def __enter__(self) -> Watch:
        _Audit.install()
        _Audit.lock.acquire()
        _Audit.active = self
        return self

    def __exit__(self, *exc: object) -> None:
        _Audit.active = None
        _Audit.lock.release()


@dataclass
class Scratch:
    """The folders of one case: ``data`` (the crafted input), ``outside`` (a secret to not read), ``out``."""

    root: Path

    def __post_init__(self) -> None:
        for d in (self.data, self.outside, self.out):
            d.mkdir(parents=True, exist_ok=True)
        self.secret.write_bytes(SECRET + b"\n")

    @property
    def data(self) -> Path:
        return self.root / "data"

    @property
    def outside(self) -> Path:
        return self.root / "outside"

    @property
    def out(self) -> Path:
        return self.root / "out"

    @property
    def secret(self) -> Path:
        return self.outside / "secret.png"

    @property
    def marker(self) -> Path:
        """A gadget creates this file if it runs."""
        return self.outside / "EXECUTED"


class _Gadget:
    """A pickle that, when loaded, runs ``touch marker`` (what a crafted snapshot would do)."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def gadget_pickle(marker: Path) -> bytes:
    """Bytes of a pickle that starts a process when unpickled."""
    return pickle.dumps({"references": _Gadget(marker)})


@dataclass(frozen=True)
class HostileCase:
    """One crafted input and the command that loads it.

    Attributes:
        name: ``room/what``, e.g. ``traces/gadget-session``.
        build: Writes the input into ``scratch.data`` and returns the ``waa`` argv that loads it, or,
            for a loader that is no command (the GUI's API), a probe: a callable that loads it and
            returns the error text it answered with (``None`` when it accepted the input).
        expect_error: Whether the command must refuse (exit 2, one ``waa <cmd>: error:`` line);
            ``False`` for inputs that are read in part (a problem noted, the rest kept).
    """

    name: str
    build: Callable[[Scratch], list[str] | Callable[[], str | None]]
    expect_error: bool = True


@dataclass
class Outcome:
    """What running one case did."""

    case: str
    rc: int | None
    stderr: str
    executed: list[str]
    outside_reads: list[str]
    traceback: str | None

    def problems(self, expect_error: bool) -> list[str]:
        out = []
        if self.executed:
            out.append(f"executed {self.executed}")
        if self.outside_reads:
            out.append(f"read outside {self.outside_reads}")
        if self.traceback:
            out.append(f"traceback:\n{self.traceback}")
        if expect_error:
            lines = [ln for ln in self.stderr.splitlines() if ln.strip()]
            errors = [ln for ln in lines if ln.startswith("waa ") and ": error: " in ln]
            if self.rc != 2 or len(errors) != 1:
                out.append(f"expected exit 2 with one 'waa <cmd>: error:' line, got {self.rc}: {self.stderr!r}")
        return out


def _leaked(out: Path) -> list[str]:
    """Files under ``out`` that hold the secret's bytes."""
    found = []
    for p in out.rglob("*"):
        if p.is_file() and not p.is_symlink():
            with contextlib.suppress(OSError):
                if SECRET in p.read_bytes():
                    found.append(str(p))
    return found


def run_case(case: HostileCase, root: Path) -> Outcome:
    """Build ``case`` under ``root`` and run its command in-process, watched."""
    s = Scratch(root)
    argv = case.build(s)
    err, out = io.StringIO(), io.StringIO()
    tb = None
    rc: int | None = None
    with Watch(str(s.outside.resolve())) as w, contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        try:
            if callable(argv):
                answer = argv()
                rc = 0 if answer is None else 2
                if answer is not None:
                    print(f"waa {case.name.split('/')[0]}: error: {answer}", file=sys.stderr)
            else:
                rc = waa_main(argv)
        except SystemExit as e:
            rc = e.code if isinstance(e.code, int) else 2
        except BaseException:  # noqa: BLE001 - anything escaping main is what the case looks for
            tb = traceback.format_exc()
    text = err.getvalue()
    if tb is None and "Traceback (most recent call last)" in text:
        tb = text
    executed = list(w.executed) + ([f"marker {s.marker}"] if s.marker.exists() else [])
    return Outcome(case.name, rc, text, executed, w.outside_reads + _leaked(s.out), tb)
