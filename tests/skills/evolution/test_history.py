"""Library versions: base record, frozen snapshots, diff, and finishing an interrupted write."""

import pytest

from tests.skills.evolution.scripted import library_copy
from waa.skills import history
from waa.skills.evolution.apply import copy_library, next_version
from waa.skills.history import HistoryError, commit, diff, ensure_base, frozen, live_version, sync_live, versions
from waa.skills.library import SkillLibrary, content_hash, load_library, resolve


def _staged_edit(lib, tmp_path):
    staged = tmp_path / "staged"
    copy_library(lib, staged)
    text = (staged / "stack" / "SKILL.md").read_text().replace("squarely", "squarely and gently")
    (staged / "stack" / "SKILL.md").write_text(text)
    m = (staged / "library.yaml").read_text().replace('version: "1"', 'version: "2"')
    (staged / "library.yaml").write_text(m)
    return staged


def test_next_version():
    """Versions count up in their last component."""
    assert [next_version(v) for v in ("1", "1.9", "beta")] == ["2", "1.10", "beta.1"]


def test_commit_diff_and_frozen(tmp_path):
    """A commit is a new frozen version; the diff shows the change; the old snapshot still loads."""
    lib = library_copy(tmp_path)
    ensure_base(lib)
    rec = commit(lib, _staged_edit(lib, tmp_path), {"operation": "revise", "skill": "stack"})
    assert rec.version == "2" and live_version(lib) == "2" and content_hash(lib) == rec.hash
    d = diff(lib, "1", "2")
    assert "+description: Place one object squarely and gently" in d and "v1/stack/SKILL.md" in d
    assert SkillLibrary.load(frozen(lib, "1")).info.version == "1"
    with pytest.raises(HistoryError, match="versions are: 1, 2"):
        frozen(lib, "7")
    assert [r.line().split()[0] for r in versions(lib)] == ["v1", "v2"]
    assert resolve(f"{lib}@1") == frozen(lib, "1") and SkillLibrary.load(resolve(f"{lib}@v1")).info.version == "1"
    assert load_library(f"{lib}@2").info.hash == rec.hash


def test_interrupted_commit_is_finished_by_sync(tmp_path, monkeypatch):
    """Killed after the record but before the live swap: the live folder is still whole, sync brings it up."""
    lib = library_copy(tmp_path)
    ensure_base(lib)
    before = content_hash(lib)
    monkeypatch.setattr(history, "sync_live", lambda root: None)
    rec = commit(lib, _staged_edit(lib, tmp_path), {"operation": "revise", "skill": "stack"})
    assert content_hash(lib) == before and live_version(lib) == "1"
    monkeypatch.undo()
    assert sync_live(lib) == "2" and content_hash(lib) == rec.hash
    assert sync_live(lib) is None


def test_no_history_yet(tmp_path):
    """Asking for a frozen version of a library that never learned says how history is made."""
    with pytest.raises(HistoryError, match="waa skills learn"):
        frozen(library_copy(tmp_path), "1")


def test_one_writer_at_a_time(tmp_path):
    """A second writer is refused while the first holds the lock; a lock left by a dead process is taken over."""
    lib = library_copy(tmp_path)
    with history.writing(lib):
        with pytest.raises(HistoryError, match="being written by another process"):
            with history.writing(lib):
                pass
    (lib / history.HISTORY_DIR / history.LOCK_FILE).write_text("999999999")
    with history.writing(lib):
        pass
    assert not (lib / history.HISTORY_DIR / history.LOCK_FILE).exists()
