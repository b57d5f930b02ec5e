"""A skill library or demonstration from elsewhere is read through its folder: what it names stays inside."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import h5py
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.skills.demo_files import libero_file
from tests.skills.hostile_cases import calibration, png_bytes, reference, state_dir, valid_reference
from tests.skills.skill_folders import copy_library, line_of
from waa.cli import main
from waa.skills import SkillLibrary, reference_rgb
from waa.skills.calibration import calibration_missing
from waa.skills.demos import read_hdf5
from waa.skills.library import content_hash, seed_path
from waa.skills.parse import parse_skill
from waa.traces.errors import RecordedDataError

_SEGMENT = st.text(alphabet="abcxyz019_-.", min_size=1, max_size=8).filter(lambda s: s not in (".", ".."))
_PLAIN = st.lists(_SEGMENT, min_size=1, max_size=4).map("/".join)
_ESCAPING = st.one_of(
    _PLAIN.map(lambda p: "/" + p),  # absolute
    st.tuples(st.lists(_SEGMENT, max_size=2), st.lists(_SEGMENT, max_size=2)).map(
        lambda t: "/".join([*t[0], "..", *t[1]])  # a '..' anywhere
    ),
)


def _library(tmp: Path) -> Path:
    lib = copy_library(tmp)
    valid_reference(lib)
    return lib


@settings(max_examples=60, deadline=None)
@given(name=_ESCAPING, key=st.sampled_from(["image", "calibration"]))
def test_generated_escaping_paths_are_refused_at_their_line(tmp_path_factory, name, key):
    """Any absolute or '..'-holding path named in a state card is refused, the message naming the card and line."""
    lib = _library(tmp_path_factory.mktemp("lib"))
    card = reference(lib, **({"image": name} if key == "image" else {"cal": name}))
    line = line_of(card, f"{key}:")
    with pytest.raises(RecordedDataError, match=rf"^{card}:{line}: .*(absolute path is|'\.\.' is) refused"):
        parse_skill(lib / "stack", [])


@settings(max_examples=60, deadline=None)
@given(name=_PLAIN)
def test_generated_plain_paths_inside_are_only_missing(tmp_path_factory, name):
    """A plain relative path that names nothing is an authoring problem at its line, never a refusal."""
    lib = _library(tmp_path_factory.mktemp("lib"))
    card = reference(lib, image=name)
    problems: list = []
    assert parse_skill(lib / "stack", problems) is None
    assert [str(p) for p in problems] == [f"{card}:{line_of(card, 'image:')}: missing image {name}"]


def test_a_link_inside_the_skill_is_followed(tmp_path):
    """A reference image that is a link to another file of the same skill loads, and its pixels are read."""
    lib = _library(tmp_path)
    (state_dir(lib) / "ref.png").rename(state_dir(lib) / "real.png")
    os.symlink("real.png", state_dir(lib) / "ref.png")
    skill = SkillLibrary.load(lib).get("stack")
    (ref,) = skill.states["stacked"].references
    assert reference_rgb(skill, ref).shape == (8, 8, 3)


def test_reference_image_is_checked_again_when_read(tmp_path):
    """An image replaced by a link out after the library was loaded is refused when the Skill Agent reads it."""
    lib = _library(tmp_path)
    skill = SkillLibrary.load(lib).get("stack")
    (ref,) = skill.states["stacked"].references
    secret = tmp_path / "secret.png"
    secret.write_bytes(png_bytes())
    ref.image.unlink()
    os.symlink(secret, ref.image)
    with pytest.raises(RecordedDataError, match="a link leading outside"):
        reference_rgb(skill, ref)


def test_content_hash_is_the_one_recorded_before(tmp_path):
    """The hash streamed through the folder equals the whole-file hash traces and histories already hold."""
    root = seed_path()
    h = hashlib.sha256()
    for p in sorted(root.rglob("*")):
        rel = p.relative_to(root)
        if p.is_file() and not any(part.startswith(".") or part == "__pycache__" for part in rel.parts):
            data = p.read_bytes()
            h.update(rel.as_posix().encode() + b"\0" + str(len(data)).encode() + b"\0" + data)
    assert content_hash(root) == "sha256:" + h.hexdigest()


def test_calibration_fields_missing_are_problems_wrong_values_are_refused():
    """Missing fields are listed for the author; a camera may be null; a bad value refuses the file."""
    assert calibration_missing(calibration(), "c.json") == []
    assert calibration_missing({"panel": "now", "rect": [0, 0, 8, 8]}, "c.json") == ["camera"]
    assert calibration_missing(calibration(camera=None), "c.json") == []
    with pytest.raises(RecordedDataError, match=r"^c\.json: camera\.K is no pinhole"):
        calibration_missing(calibration(camera_K=[[8, 0, 4], [0, 8, 4], [0, 1, 1]]), "c.json")
    with pytest.raises(RecordedDataError, match=r"^c\.json: rect width must be a whole number in \[1"):
        calibration_missing(calibration(rect=[0, 0, 0, 8]), "c.json")
    with pytest.raises(RecordedDataError, match=r"^c\.json: 'camera' lacks T_base_cam"):
        calibration_missing(
            {
                "panel": "now",
                "rect": [0, 0, 8, 8],
                "camera": {"name": "a", "width": 8, "height": 8, "K": np.eye(3).tolist()},
            },
            "c.json",
        )


def test_hdf5_external_link_inside_the_folder_is_read(tmp_path):
    """An external link to a file beside the demonstration (inside its folder) is followed and its data used."""
    path = libero_file(tmp_path / "demo.hdf5", n_demos=1)
    with h5py.File(path, "a") as h:
        pos = np.asarray(h["data/demo_0/obs/ee_pos"])
        del h["data/demo_0/obs/ee_pos"]
        h["data/demo_0/obs/ee_pos"] = h5py.ExternalLink("parts.h5", "/ee_pos")
    with h5py.File(tmp_path / "parts.h5", "w") as h:
        h["ee_pos"] = pos + 1.0
    (demo,) = read_hdf5(path)
    assert demo.frames[0].ee_position == [round(float(v), 5) for v in pos[0] + 1.0]


def test_learn_skips_a_refused_demonstration_and_says_why(tmp_path, capsys):
    """`waa skills learn` reads no model for a refused demonstration: it is skipped with its 'FILE: reason'."""
    lib = copy_library(tmp_path)
    demo = libero_file(tmp_path / "demo.hdf5", n_demos=1)
    with h5py.File(demo, "a") as h:
        h["data/demo_0/obs/ee_pos"][5, 1] = np.nan
    argv = ["skills", "learn", "--demos", str(demo), "--library", str(lib)]
    assert main([*argv, "--model", "m", "--base-url", "http://127.0.0.1:9/v1"]) == 2  # nothing left to learn from
    out, err = capsys.readouterr()
    assert f"skipped: {demo}:data/demo_0/obs/ee_pos: holds values that are not finite" in out
    assert err.startswith("waa skills learn: error:") and len(err.strip().splitlines()) == 1


def test_validate_prints_one_line_for_a_refused_library(tmp_path, capsys):
    """A refused library is one error line and exit 2, distinct from the FILE:LINE problem list (exit 1)."""
    lib = _library(tmp_path)
    (state_dir(lib) / "ref.json").write_text(json.dumps(calibration()).replace("8.0", "NaN", 1))
    assert main(["skills", "validate", str(lib)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        f"waa skills validate: error: {state_dir(lib) / 'ref.json'}: not valid JSON: NaN is not a finite number"
    ]
