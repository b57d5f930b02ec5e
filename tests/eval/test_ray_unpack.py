"""The Ray driver's unpacking of an episode archive (no Ray needed): whole folders in, nothing out."""

import io
import tarfile

import pytest

from waa.eval.errors import EvalError
from waa.eval.ray_backend import _unpack


def pack(files: dict[str, bytes]) -> bytes:
    """A .tar.gz as a Ray task packs an episode folder (arcname '.')."""
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w:gz") as tar:
        for name, data in files.items():
            info = tarfile.TarInfo(f"./{name}")
            info.size = len(data)
            tar.addfile(info, io.BytesIO(data))
    return buf.getvalue()


def test_an_archive_replaces_the_folder_whole(tmp_path):
    """The unpacked folder holds exactly the archive's files (a stale file of an earlier attempt is gone)."""
    folder = tmp_path / "run" / "episodes" / "t" / "init_0"
    folder.mkdir(parents=True)
    (folder / "stale.txt").write_text("old attempt")
    _unpack(pack({"episode.json": b"{}", "canvas/turn_0001.png": b"png"}), folder)
    assert sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*")) == [
        "canvas",
        "canvas/turn_0001.png",
        "episode.json",
    ]
    assert [p.name for p in folder.parent.iterdir()] == ["init_0"]  # no staging folder left


@pytest.mark.parametrize(
    ("limits", "match"),
    [({"max_bytes": 10}, "over the limit of 10"), ({"max_members": 1}, "more than 1 members")],
)
def test_archives_over_the_bounds_are_refused(tmp_path, limits, match):
    """Too many bytes or members: refused before anything is written, the old folder kept."""
    folder = tmp_path / "init_0"
    folder.mkdir()
    (folder / "episode.json").write_text("kept")
    with pytest.raises(EvalError, match=match):
        _unpack(pack({"a": b"x" * 20, "b": b"y"}), folder, **limits)
    assert (folder / "episode.json").read_text() == "kept" and [p.name for p in tmp_path.iterdir()] == ["init_0"]
