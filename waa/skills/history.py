"""Library versions: every accepted edit is a new frozen version with its provenance.

::

    <library>/.history/versions.jsonl   one record per version: version, parent, hash, time, edit
    <library>/.history/v<VERSION>/      the whole library at that version (read-only files)

A snapshot is a complete library, so ``--skills <library>/.history/v3`` (or :func:`frozen`)
evaluates exactly that version. Writes go snapshot first (written under a temporary name,
then renamed), then the record, then the live folder; a run killed in between leaves the
live library at the previous version or the new one, and :func:`sync_live` finishes the job.
"""

from __future__ import annotations

import contextlib
import difflib
import json
import os
import shutil
import stat
import time
from collections.abc import Iterator
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from waa.skills.errors import SkillError
from waa.skills.frontmatter import read_yaml
from waa.skills.library import MANIFEST, content_hash, skill_folders
from waa.skills.recorded import open_folder
from waa.traces.errors import RecordedDataError

HISTORY_DIR = ".history"
VERSIONS_FILE = "versions.jsonl"
LOCK_FILE = ".lock"
#: Most versions one history may record.
MAX_VERSIONS = 10_000
_RECORD_FIELDS = {"version", "parent", "hash", "created_at", "edit"}


class HistoryError(SkillError):
    """A version that does not exist, or a history that cannot be written."""


@dataclass
class VersionRecord:
    """One library version.

    Attributes:
        version: The manifest's version.
        parent: The version it was made from (``None`` for the first recorded one).
        hash: Content hash of the snapshot.
        created_at: Unix time.
        edit: What changed and why: operation, skill, demonstration, frames, candidate, reviewer verdicts,
            models (``None`` for the first recorded version).
    """

    version: str
    parent: str | None
    hash: str
    created_at: float
    edit: dict[str, Any] | None = field(default=None)

    def line(self) -> str:
        """One line for ``waa skills history``."""
        when = time.strftime("%Y-%m-%d %H:%M", time.gmtime(self.created_at))
        if not self.edit:
            return f"v{self.version:<5} {when}  base library  {self.hash[:19]}"
        e = self.edit
        frames = ",".join(str(f) for f in e.get("frames", []))
        rounds = len(e.get("rounds", []))
        return (
            f"v{self.version:<5} {when}  {e.get('operation', '?'):<7} {e.get('skill', '?'):<22} "
            f"from {e.get('demonstration', '?')} frames {frames or '-'}; reviewed in {rounds} round(s)  "
            f"{self.hash[:19]}"
        )


def _dir(root: Path) -> Path:
    return Path(root) / HISTORY_DIR


def snapshot_path(root: Path, version: str) -> Path:
    return _dir(root) / f"v{version}"


def _record(obj: Any, where: str) -> VersionRecord:
    """A decoded line of ``versions.jsonl`` as a record, every field of the kind it must be."""
    if (
        not isinstance(obj, dict)
        or set(obj) - _RECORD_FIELDS
        or not {"version", "parent", "hash", "created_at"} <= set(obj)
    ):
        raise HistoryError(f"{where}: unreadable version record: needs version, parent, hash, created_at, edit")
    rec = VersionRecord(**obj)
    if not isinstance(rec.version, str) or not rec.version or not isinstance(rec.hash, str):
        raise HistoryError(f"{where}: unreadable version record: 'version' and 'hash' must be texts")
    if rec.parent is not None and not isinstance(rec.parent, str):
        raise HistoryError(f"{where}: unreadable version record: 'parent' must be a text or null")
    t = rec.created_at
    if isinstance(t, bool) or not isinstance(t, int | float) or not 0 <= t < 1e11:
        raise HistoryError(f"{where}: unreadable version record: 'created_at' must be a Unix time (got {t!r})")
    if rec.edit is not None:
        _check_edit(rec.edit, f"{where}: unreadable version record")
    return rec


def _check_edit(edit: Any, where: str) -> None:
    """The fields of an edit that ``waa skills history`` prints, each of the kind it prints."""
    if not isinstance(edit, dict):
        raise HistoryError(f"{where}: 'edit' must be an object or null")
    for key in ("operation", "skill", "demonstration", "rationale", "calls", "source"):
        if key in edit and not isinstance(edit[key], str):
            raise HistoryError(f"{where}: edit.{key} must be a text")
    if not isinstance(edit.get("frames", []), list):
        raise HistoryError(f"{where}: edit.frames must be a list")
    rounds = edit.get("rounds", [])
    if not isinstance(rounds, list) or not all(isinstance(r, dict) and {"round", "verdict"} <= set(r) for r in rounds):
        raise HistoryError(f"{where}: edit.rounds must be a list of {{round, verdict, issues}} objects")
    for r in rounds:
        issues = r.get("issues", [])
        if not isinstance(issues, list) or not all(isinstance(i, str) for i in issues):
            raise HistoryError(f"{where}: edit.rounds[].issues must be a list of texts")


def versions(root: str | Path) -> list[VersionRecord]:
    """Every recorded version, oldest first (empty for a library without history).

    Raises:
        HistoryError: For a record that is unreadable or of the wrong shape.
        RecordedDataError: If the history file leaves the library (a link) or a line is over its limit.
    """
    folder = open_folder(root)
    rel = f"{HISTORY_DIR}/{VERSIONS_FILE}"
    if not folder.path(rel, "version history", must_exist=False).is_file():
        return []
    out = []
    for i, obj in folder.read_jsonl(rel, max_lines=MAX_VERSIONS):
        if isinstance(obj, RecordedDataError):
            raise HistoryError(f"unreadable version record: {obj}")
        out.append(_record(obj, f"{folder.name(rel)}:{i}"))
    return out


def live_version(root: Path) -> str:
    """The version the live library's manifest names."""
    return str(read_yaml(open_folder(root), MANIFEST).data.get("version", ""))


def _write_records(root: Path, records: list[VersionRecord]) -> None:
    path = _dir(root) / VERSIONS_FILE
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        for r in records:
            f.write(json.dumps(asdict(r), ensure_ascii=False) + "\n")
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _freeze(folder: Path) -> None:
    for p in folder.rglob("*"):
        if p.is_file():
            p.chmod(p.stat().st_mode & ~(stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH))


def _snapshot(src: Path, root: Path, version: str) -> Path:
    final = snapshot_path(root, version)
    if final.exists():
        raise HistoryError(f"version {version} already exists in {_dir(root)}; the library's version was reused")
    tmp = _dir(root) / f".tmp-v{version}-{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    shutil.copytree(src, tmp, ignore=lambda d, names: [n for n in names if n.startswith(".")])
    _freeze(tmp)
    os.rename(tmp, final)
    return final


def ensure_base(root: str | Path) -> list[VersionRecord]:
    """Record the live library as the first version when it has no history yet."""
    root = Path(root)
    records = versions(root)
    if records:
        return records
    _dir(root).mkdir(exist_ok=True)
    v = live_version(root)
    snap = snapshot_path(root, v)
    if not snap.exists():
        _snapshot(root, root, v)
    records = [VersionRecord(v, None, content_hash(snap), time.time(), None)]
    _write_records(root, records)
    return records


def _replace_entry(root: Path, name: str, source: Path | None) -> None:
    """Swap one top-level entry of the live library for ``source``'s (removed when ``source`` is None)."""
    target = root / name
    old = root / f".old-{name}-{os.getpid()}"
    if source is not None:
        new = root / f".new-{name}-{os.getpid()}"
        shutil.rmtree(new, ignore_errors=True)
        if source.is_dir():
            shutil.copytree(source, new)
            for p in [new, *new.rglob("*")]:
                p.chmod(p.stat().st_mode | stat.S_IWUSR)
        else:
            shutil.copyfile(source, new)
    if target.exists():
        os.rename(target, old)
    if source is not None:
        os.rename(new, target)
    if old.is_dir():
        shutil.rmtree(old)
    elif old.exists():
        old.unlink()


def sync_live(root: str | Path) -> str | None:
    """Bring the live library to the latest recorded version; returns it when something was changed."""
    root = Path(root)
    records = versions(root)
    if not records:
        return None
    latest = records[-1]
    snap = snapshot_path(root, latest.version)
    if live_version(root) == latest.version and content_hash(root) == latest.hash:
        return None
    if not snap.is_dir():
        raise HistoryError(f"the snapshot of version {latest.version} is missing ({snap})")
    names = {p.name for p in skill_folders(snap)} | {p.name for p in skill_folders(root)}
    for name in sorted(names):
        _replace_entry(root, name, snap / name if (snap / name).exists() else None)
    _replace_entry(root, MANIFEST, snap / MANIFEST)
    return latest.version


def commit(root: str | Path, staged: Path, edit: dict[str, Any]) -> VersionRecord:
    """Make a staged library (see :func:`waa.skills.evolution.apply.stage_edit`) the next version.

    Raises:
        HistoryError: If the staged version already exists or the history cannot be written; the live
            library then stays at its version.
    """
    root = Path(root)
    records = ensure_base(root)
    version = live_version(staged)
    snap = _snapshot(staged, root, version)
    record = VersionRecord(version, records[-1].version, content_hash(snap), time.time(), edit)
    try:
        _write_records(root, [*records, record])
    except OSError as e:
        shutil.rmtree(snap, ignore_errors=True)
        raise HistoryError(f"cannot record version {version}: {e}") from e
    sync_live(root)
    return record


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


@contextlib.contextmanager
def writing(root: str | Path) -> Iterator[None]:
    """Hold the library's write lock for the ``with`` block (one learning run at a time per library).

    Raises:
        HistoryError: If another live process holds it (a lock left by a dead process is taken over).
    """
    path = _dir(Path(root)) / LOCK_FILE
    path.parent.mkdir(parents=True, exist_ok=True)
    for _ in range(2):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            break
        except FileExistsError:
            try:
                pid = int(open_folder(root).read_text(f"{HISTORY_DIR}/{LOCK_FILE}", "lock", limit=64).strip() or 0)
            except (OSError, ValueError, RecordedDataError):
                pid = 0
            if pid and _alive(pid):
                raise HistoryError(f"{root} is being written by another process (pid {pid}); wait for it") from None
            path.unlink(missing_ok=True)  # left by a process that died
    else:
        raise HistoryError(f"cannot take the write lock {path}")
    try:
        os.write(fd, str(os.getpid()).encode())
        os.close(fd)
        yield
    finally:
        path.unlink(missing_ok=True)


def frozen(root: str | Path, version: str | None = None) -> Path:
    """The read-only snapshot of ``version`` (default: the latest), a library folder for ``--skills``."""
    records = versions(root)
    if not records:
        raise HistoryError(f"{root} has no version history yet (it is created by `waa skills learn`)")
    wanted = str(version).lstrip("v") if version is not None else records[-1].version
    known = [r.version for r in records]
    if wanted not in known:
        raise HistoryError(f"no version {wanted!r} in {root}; versions are: {', '.join(known)}")
    open_folder(root).path(f"{HISTORY_DIR}/v{wanted}", f"snapshot of version {wanted}", must_exist=False)
    return snapshot_path(Path(root), wanted)


def diff(root: str | Path, v1: str, v2: str) -> str:
    """Unified diff of the text files of two versions; images and other binaries listed as added/removed/changed.

    Both snapshots are read through their folders (links out skipped, every file bounded).
    """
    a, b = open_folder(frozen(root, v1)), open_folder(frozen(root, v2))
    fa, fb = set(a.walk()), set(b.walk())
    limit = a.limits.image_bytes
    out: list[str] = []
    for rel in sorted(fa | fb):
        in_a, in_b = rel in fa, rel in fb
        if rel.endswith((".md", ".yaml", ".json")):
            ta = a.read_text(rel).splitlines(keepends=True) if in_a else []
            tb = b.read_text(rel).splitlines(keepends=True) if in_b else []
            out += difflib.unified_diff(ta, tb, f"v{a.given.name[1:]}/{rel}", f"v{b.given.name[1:]}/{rel}")
        elif not in_a:
            out.append(f"added {rel}\n")
        elif not in_b:
            out.append(f"removed {rel}\n")
        elif a.read_bytes(rel, limit=limit) != b.read_bytes(rel, limit=limit):
            out.append(f"changed {rel}\n")
    return "".join(out)
