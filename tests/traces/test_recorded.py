"""Tests for RecordedFolder: every path named inside recorded data stays inside its folder, reads are bounded."""

import io
import os
import zipfile

import h5py
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from PIL import Image

from waa.traces.errors import RecordedDataError
from waa.traces.recorded import ReadLimits, RecordedFolder, check_relative

PART = st.text(alphabet="abcxyz._-", min_size=1, max_size=8).filter(lambda p: p not in (".", ".."))


@given(st.lists(PART, min_size=0, max_size=3), st.lists(PART, min_size=0, max_size=3))
def test_any_path_with_dotdot_is_refused(before, after):
    """A '..' anywhere in a relative path is refused, whatever surrounds it."""
    with pytest.raises(RecordedDataError, match=r"'\.\.' is refused"):
        check_relative("/".join([*before, "..", *after]))


@given(st.lists(PART, min_size=1, max_size=4))
def test_any_absolute_path_is_refused(parts):
    """An absolute path (POSIX or a Windows drive) is refused."""
    for p in ("/" + "/".join(parts), "C:/" + "/".join(parts), "\\\\" + "\\".join(parts)):
        with pytest.raises(RecordedDataError, match="absolute path is refused"):
            check_relative(p)


@given(st.lists(PART, min_size=1, max_size=4))
def test_a_plain_relative_path_resolves_inside(tmp_path_factory, parts):
    """A relative path without '..' resolves to a path inside the folder."""
    root = tmp_path_factory.mktemp("root")
    p = RecordedFolder(root).path("/".join(parts), must_exist=False)
    assert p == root.resolve() / "/".join(parts)


def test_links_out_are_refused_and_links_inside_followed(tmp_path):
    """A symlink (file or folder) that leaves the folder is refused; one that stays inside is read."""
    root, outside = tmp_path / "root", tmp_path / "outside"
    (root / "sub").mkdir(parents=True)
    outside.mkdir()
    (outside / "secret").write_text("s")
    (root / "sub" / "real.txt").write_text("inside")
    (root / "out").symlink_to(outside / "secret")
    (root / "dir").symlink_to(outside)
    (root / "in").symlink_to(root / "sub" / "real.txt")
    f = RecordedFolder(root)
    for rel in ("out", "dir/secret"):
        with pytest.raises(RecordedDataError, match="a link leading outside"):
            f.read_text(rel)
    assert f.read_text("in") == "inside"
    assert list(f.walk("*.txt")) == ["sub/real.txt"] and "dir/secret" not in list(f.walk())


def test_sizes_are_bounded(tmp_path):
    """A file, a JSON line and an image over their limits are refused without being read whole."""
    limits = ReadLimits(json_file_bytes=100, json_line_bytes=50, image_pixels=100)
    (tmp_path / "big.json").write_text("[" + "1," * 100 + "1]")
    (tmp_path / "t.jsonl").write_text('{"a": 1}\n' + '{"b": "' + "x" * 200 + '"}\n{"c": 3}\n')
    Image.new("RGB", (20, 20)).save(tmp_path / "im.png")
    f = RecordedFolder(tmp_path, limits)
    with pytest.raises(RecordedDataError, match="over the limit of 100"):
        f.read_json("big.json")
    items = [x for _, x in f.read_jsonl("t.jsonl")]
    assert items[0] == {"a": 1} and isinstance(items[1], RecordedDataError) and items[2] == {"c": 3}
    with pytest.raises(RecordedDataError, match="20x20 pixels, over the limit of 100"):
        f.open_image("im.png")
    with pytest.raises(RecordedDataError, match="more than 1 records"):
        list(f.read_jsonl("t.jsonl", max_lines=1))


def test_json_numbers_must_be_finite(tmp_path):
    """NaN and Infinity literals are refused."""
    (tmp_path / "a.json").write_text('{"x": [1, Infinity]}')
    with pytest.raises(RecordedDataError, match="Infinity is not a finite number"):
        RecordedFolder(tmp_path).read_json("a.json")


def test_npz_without_pickles_and_without_zip_bombs(tmp_path):
    """An object array (a pickle inside) and arrays whose declared size is over the limit are refused."""
    np.savez(tmp_path / "obj.npz", a=np.array([{"x": 1}], dtype=object))
    np.savez_compressed(tmp_path / "big.npz", a=np.zeros(10_000))
    f = RecordedFolder(tmp_path, ReadLimits(array_bytes=1000))
    with pytest.raises(RecordedDataError, match="allow_pickle=False"):
        RecordedFolder(tmp_path).load_npz("obj.npz")
    with pytest.raises(RecordedDataError, match="arrays of 80128 bytes, over the limit of 1000"):
        f.load_npz("big.npz")


def test_images_must_decode_as_png_jpeg_or_webp(tmp_path):
    """Truncated PNGs and other formats (a GIF) are refused; a PNG is read."""
    buf = io.BytesIO()
    Image.new("RGB", (8, 8), "red").save(buf, format="PNG")
    (tmp_path / "ok.png").write_bytes(buf.getvalue())
    (tmp_path / "cut.png").write_bytes(buf.getvalue()[:30])
    Image.new("RGB", (8, 8)).save(tmp_path / "x.gif")
    f = RecordedFolder(tmp_path)
    assert f.open_image("ok.png").size == (8, 8)
    for rel in ("cut.png", "x.gif"):
        with pytest.raises(RecordedDataError, match="not a readable image"):
            f.open_image(rel)


def test_hdf5_external_links_must_stay_inside(tmp_path):
    """An external link or virtual-dataset source naming a file outside is refused; one inside is accepted."""
    root, outside = tmp_path / "root", tmp_path / "outside"
    root.mkdir()
    outside.mkdir()
    with h5py.File(outside / "secret.h5", "w") as h:
        h["x"] = np.arange(3)
    with h5py.File(root / "inner.h5", "w") as h:
        h["x"] = np.arange(3)
    with h5py.File(root / "ok.h5", "w") as h:
        h["data/link"] = h5py.ExternalLink("inner.h5", "/x")
    with h5py.File(root / "bad.h5", "w") as h:
        h["data/link"] = h5py.ExternalLink(os.path.relpath(outside / "secret.h5", root), "/x")
    with h5py.File(root / "abs.h5", "w") as h:
        h["data/link"] = h5py.ExternalLink(str(outside / "secret.h5"), "/x")
    layout = h5py.VirtualLayout(shape=(3,), dtype="i8")
    layout[:] = h5py.VirtualSource(str(outside / "secret.h5"), "x", shape=(3,))
    with h5py.File(root / "vds.h5", "w") as h:
        h.create_virtual_dataset("v", layout)
    f = RecordedFolder(root)
    with f.open_hdf5("ok.h5") as h:
        assert list(h["data/link"][()]) == [0, 1, 2]
    for rel, match in [("bad.h5", "'..' is refused"), ("abs.h5", "absolute path"), ("vds.h5", "absolute path")]:
        with pytest.raises(RecordedDataError, match=match):
            f.open_hdf5(rel)
    (root / "cut.h5").write_bytes((root / "inner.h5").read_bytes()[:100])
    with pytest.raises(RecordedDataError, match="not a readable HDF5 file"):
        f.open_hdf5("cut.h5")


def test_zip_that_is_not_npz_is_refused(tmp_path):
    """A zip holding something other than .npy members does not load."""
    with zipfile.ZipFile(tmp_path / "z.npz", "w") as z:
        z.writestr("a.npy", b"not an npy header")
    with pytest.raises(RecordedDataError, match="member 'a' is not an array"):
        RecordedFolder(tmp_path).load_npz("z.npz")
