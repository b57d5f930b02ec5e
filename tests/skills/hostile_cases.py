"""Hostile skill libraries, traces and demonstration files for ``waa skills validate | capture | segment | learn``.

Every input is made here, by the test (no binaries are committed): symlinks out of the library, traversal and
absolute paths in front matter, YAML tags and alias bombs, corrupt and pixel-bomb PNGs, calibrations with NaN,
infinity or a K that is not 3x3, HDF5 files with external links or virtual datasets that leave their folder,
truncated, with NaN, of the wrong shape or of a huge declared size, and files of 100 MB (sparse: they cost no
disk). :data:`CASES` is what ``tests/test_hostile.py`` runs; :data:`REASONS` says, per case, a fragment the one
error line must hold (why it was refused), so a case cannot pass by failing for another reason.
"""

from __future__ import annotations

import json
import os
import struct
import zlib
from collections.abc import Callable
from pathlib import Path

import h5py
import numpy as np
from PIL import Image

from tests.hostile import HostileCase, Scratch, gadget_pickle
from tests.skills.demo_files import libero_file
from tests.skills.skill_folders import copy_library
from waa.skills.frontmatter import write_marked


def preload() -> None:
    """Import now every module the commands load lazily (the ``waa`` parser's, Pillow's decoders, the OpenAI
    client's): the watch counts loading compiled code (``marshal.loads``) as execution, and importing our own
    installed code is not what a case looks for; a case must show only what reading its data did."""
    import encodings.cp437  # noqa: F401  (zipfile decodes member names of an .npz with it)

    import openai

    import waa.skills.capture  # noqa: F401
    import waa.skills.evolution.learn  # noqa: F401
    from waa.cli import build_parser

    build_parser()
    Image.init()
    openai.OpenAI(api_key="preload", base_url=LEARN_MODEL[-1])


HUGE = 100 * (1 << 20)  # 100 MB
#: The model flags of ``learn``: a local endpoint needs no key, and no case gets as far as calling it.
LEARN_MODEL = ["--model", "hostile-test", "--base-url", "http://127.0.0.1:9/v1"]


# ---------------------------------------------------------------------------------------------- building blocks
def png_bytes(size: tuple[int, int] = (8, 8)) -> bytes:
    """A small valid PNG."""
    import io

    buf = io.BytesIO()
    Image.new("RGB", size, (200, 40, 40)).save(buf, "PNG")
    return buf.getvalue()


def pixel_bomb_png(side: int = 5_000) -> bytes:
    """A PNG of a few hundred bytes whose header claims ``side`` x ``side`` pixels (a decompression bomb)."""

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    ihdr = struct.pack(">IIBBBBB", side, side, 1, 0, 0, 0, 0)  # 1-bit greyscale
    idat = zlib.compress(b"\0" * 1024)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", idat) + chunk(b"IEND", b"")


def calibration(**changes: object) -> dict:
    """A valid reference calibration (an 8x8 panel with a pinhole camera), with ``changes`` applied."""
    cam = {"name": "agentview", "width": 8, "height": 8, "K": [[8.0, 0.0, 4.0], [0.0, 8.0, 4.0], [0.0, 0.0, 1.0]]}
    cam["T_base_cam"] = np.eye(4).tolist()
    out = {"panel": "now", "rect": [0, 0, 8, 8], "camera": cam}
    for k, v in changes.items():
        if k.startswith("camera_"):
            cam[k.removeprefix("camera_")] = v
        else:
            out[k] = v
    return out


def library(s: Scratch) -> Path:
    """A valid two-skill library (copies of seed skills) under ``s.data``."""
    return copy_library(s.data)


def state_dir(lib: Path) -> Path:
    """The state folder the cases put their reference into."""
    return lib / "stack" / "states" / "stacked"


def reference(lib: Path, image: str = "ref.png", cal: str = "ref.json") -> Path:
    """Write the ``stacked`` state card naming one reference ``image`` with ``cal``; returns the card."""
    card = state_dir(lib) / "STATE.md"
    ref = {"id": "r1", "image": image, "polarity": "positive", "panel": "now", "calibration": cal, "caption": "c"}
    data = {"id": "stacked", "holds": "The top object rests level on the base.", "checks": ["Not tilted."]}
    write_marked(card, {**data, "references": [ref]}, "")
    return card


def valid_reference(lib: Path) -> Path:
    """A reference whose image and calibration are both fine (the case then spoils one of them)."""
    (state_dir(lib) / "ref.png").write_bytes(png_bytes())
    (state_dir(lib) / "ref.json").write_text(json.dumps(calibration()))
    return reference(lib)


def replace_front(path: Path, old: str, new: str) -> None:
    """Replace ``old`` in a skill file's text (it must be there)."""
    text = path.read_text()
    assert old in text, (path, old)
    path.write_text(text.replace(old, new, 1))


def sparse(path: Path, head: bytes, size: int = HUGE) -> Path:
    """A file of ``size`` bytes that starts with ``head`` (the rest a hole: no disk is used)."""
    with open(path, "wb") as f:
        f.write(head)
        f.truncate(size)
    return path


def canvas_calibration() -> dict:
    """A Canvas calibration with one ``now`` panel of 8x8 at the origin of a 16x16 Canvas."""
    panel = {"name": "now", "title": "NOW", "contact": False, "rect": [0, 0, 8, 8], "camera": calibration()["camera"]}
    return {"width": 16, "height": 16, "panels": [panel]}


def episode(s: Scratch, state: bool = False) -> Path:
    """A valid one-turn episode folder under ``s.data`` (Canvas + calibration, optionally a simulator state)."""
    from waa.traces import EpisodeInfo, EpisodeWriter

    run = s.data / "run"
    info = EpisodeInfo("robosuite/lift", 0, "lift the cube", {"name": "scripted"})
    with EpisodeWriter(run, info) as w:
        w.record_turn(
            prompt="p",
            call={"name": "open_gripper", "arguments": {}},
            feedback={"ok": True, "message": "opened", "moved_robot": True},
            canvas=np.zeros((16, 16, 3), np.uint8),
            state={"task": "robosuite/lift", "gripper_closed": False, "mujoco": [0.0, 1.0]} if state else None,
            extra={"canvas_calibration": canvas_calibration()},
        )
        w.finish(True)
    return run


def edit_turn(run: Path, **fields: object) -> None:
    """Set ``fields`` in the first turn record of ``run``."""
    path = run / "turns.jsonl"
    rows = [json.loads(r) for r in path.read_text().splitlines() if r.strip()]
    rows[0].update(fields)
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))


def capture_argv(run: Path, lib: Path) -> list[str]:
    return [
        "skills",
        "capture",
        str(run),
        "--turn",
        "1",
        "--panel",
        "now",
        "--to",
        "stack/stacked",
        "--library",
        str(lib),
    ]


def segment_argv(path: Path) -> list[str]:
    return ["skills", "segment", str(path), "--no-restore"]


def outside_hdf5(s: Scratch) -> Path:
    """An HDF5 file in the outside folder holding the secret's bytes as a dataset."""
    path = s.outside / "ext.h5"
    with h5py.File(path, "w") as h:
        h["ee_pos"] = np.zeros((40, 3))
        h["secret"] = np.frombuffer(s.secret.read_bytes(), np.uint8)
    return path


# ---------------------------------------------------------------------------------------------- validate
def _link_image(s: Scratch) -> list[str]:
    lib = library(s)
    (state_dir(lib) / "ref.json").write_text(json.dumps(calibration()))
    os.symlink(s.secret, state_dir(lib) / "ref.png")
    reference(lib)
    return ["skills", "validate", str(lib)]


def _link_skill_folder(s: Scratch) -> list[str]:
    lib = library(s)
    (s.outside / "stolen").mkdir()
    (s.outside / "stolen" / "SKILL.md").write_text((lib / "stack" / "SKILL.md").read_text())
    os.symlink(s.outside / "stolen", lib / "stolen")
    return ["skills", "validate", str(lib)]


def _link_stray_file(s: Scratch) -> list[str]:
    lib = library(s)  # named by nothing, but the content hash and every copy of the library would read it
    os.symlink(s.secret, lib / "stack" / "notes.txt")
    return ["skills", "validate", str(lib)]


def _named(image: str | None = None, cal: str | None = None) -> Callable[[Scratch], list[str]]:
    def build(s: Scratch) -> list[str]:
        lib = library(s)
        valid_reference(lib)
        path = lambda v: v.format(secret=s.secret, outside=s.outside)  # noqa: E731
        reference(lib, path(image) if image else "ref.png", path(cal) if cal else "ref.json")
        return ["skills", "validate", str(lib)]

    return build


def _yaml(old: str, new: str) -> Callable[[Scratch], list[str]]:
    def build(s: Scratch) -> list[str]:
        lib = library(s)
        replace_front(lib / "stack" / "SKILL.md", old, new.format(marker=s.marker))
        return ["skills", "validate", str(lib)]

    return build


_BOMB = "".join(f"b{i}: &b{i} [" + ", ".join([f"*b{i - 1}"] * 9) + "]\n" for i in range(1, 9))


def _huge_front_matter(s: Scratch) -> list[str]:
    lib = library(s)
    sparse(lib / "stack" / "SKILL.md", b"---\nname: stack\ndescription: '")
    return ["skills", "validate", str(lib)]


def _image(data: Callable[[], bytes]) -> Callable[[Scratch], list[str]]:
    def build(s: Scratch) -> list[str]:
        lib = library(s)
        valid_reference(lib)
        (state_dir(lib) / "ref.png").write_bytes(data())
        return ["skills", "validate", str(lib)]

    return build


def _huge_image(s: Scratch) -> list[str]:
    lib = library(s)
    valid_reference(lib)
    sparse(state_dir(lib) / "ref.png", png_bytes())
    return ["skills", "validate", str(lib)]


def _calibration(text: Callable[[], str]) -> Callable[[Scratch], list[str]]:
    def build(s: Scratch) -> list[str]:
        lib = library(s)
        valid_reference(lib)
        (state_dir(lib) / "ref.json").write_text(text())
        return ["skills", "validate", str(lib)]

    return build


def _fifo(s: Scratch) -> list[str]:
    lib = library(s)  # reading a FIFO blocks for ever: it must be refused before anything reads the files
    os.mkfifo(lib / "stack" / "pipe.md")
    return ["skills", "validate", str(lib)]


def _history_link(s: Scratch) -> list[str]:
    lib = library(s)
    (lib / ".history").mkdir()
    os.symlink(s.secret, lib / ".history" / "versions.jsonl")
    return ["skills", "history", "--library", str(lib)]


def _frozen_link(s: Scratch) -> list[str]:
    lib = library(s)
    (lib / ".history").mkdir()
    record = {"version": "1", "parent": None, "hash": "sha256:0", "created_at": 0.0, "edit": None}
    (lib / ".history" / "versions.jsonl").write_text(json.dumps(record) + "\n")
    (s.outside / "v1").mkdir()
    os.symlink(s.outside / "v1", lib / ".history" / "v1")
    return ["skills", "validate", f"{lib}@1"]


def _history_record(s: Scratch) -> list[str]:
    lib = library(s)  # a created_at no clock can show: formatting it must not raise
    (lib / ".history").mkdir()
    record = {"version": "1", "parent": None, "hash": "sha256:0", "created_at": 1e300, "edit": None}
    (lib / ".history" / "versions.jsonl").write_text(json.dumps(record) + "\n")
    return ["skills", "history", "--library", str(lib)]


def _history_edit(s: Scratch) -> list[str]:
    lib = library(s)  # an edit whose rounds are no objects: printing them must not raise
    (lib / ".history").mkdir()
    edit = {"operation": "add", "skill": "x", "rounds": [1, "accept"], "frames": 7}
    record = {"version": "1", "parent": None, "hash": "sha256:0", "created_at": 0.0, "edit": edit}
    (lib / ".history" / "versions.jsonl").write_text(json.dumps(record) + "\n")
    return ["skills", "history", "--library", str(lib), "--verbose"]


# ---------------------------------------------------------------------------------------------- capture
def _capture_canvas_link(s: Scratch) -> list[str]:
    run, lib = episode(s), library(s)
    canvas = run / "canvas" / "turn_0001.png"
    canvas.unlink()
    os.symlink(s.secret, canvas)
    return capture_argv(run, lib)


def _capture_canvas_traversal(s: Scratch) -> list[str]:
    run, lib = episode(s), library(s)
    edit_turn(run, canvas="../../outside/secret.png")
    return capture_argv(run, lib)


def _capture_truncated_canvas(s: Scratch) -> list[str]:
    run, lib = episode(s), library(s)
    canvas = run / "canvas" / "turn_0001.png"
    canvas.write_bytes(canvas.read_bytes()[:40])
    return capture_argv(run, lib)


def _capture_header_link(s: Scratch) -> list[str]:
    run, lib = episode(s), library(s)
    (s.outside / "episode.json").write_text((run / "episode.json").read_text())
    (run / "episode.json").unlink()
    os.symlink(s.outside / "episode.json", run / "episode.json")
    return capture_argv(run, lib)


def _capture_into_link(s: Scratch) -> list[str]:
    run, lib = episode(s), library(s)  # the crop would be written through this link onto the secret
    os.symlink(s.secret, state_dir(lib) / "stacked_now_t1.png")
    return capture_argv(run, lib)


def _capture_sidecar_traversal(s: Scratch) -> list[str]:
    run, lib = episode(s), library(s)  # no calibration in the record: the JSON beside the Canvas is read
    edit_turn(run, extra={}, canvas="../../outside/secret.png")
    return capture_argv(run, lib)


# ---------------------------------------------------------------------------------------------- segment
def _hdf5(spoil: Callable[[h5py.File, Scratch], None]) -> Callable[[Scratch], list[str]]:
    def build(s: Scratch) -> list[str]:
        path = libero_file(s.data / "demo.hdf5", n_demos=1)
        with h5py.File(path, "a") as h:
            spoil(h, s)
        return segment_argv(path)

    return build


def _external_absolute(h: h5py.File, s: Scratch) -> None:
    del h["data/demo_0/obs/ee_pos"]
    h["data/demo_0/obs/ee_pos"] = h5py.ExternalLink(str(outside_hdf5(s)), "/ee_pos")


def _external_relative(h: h5py.File, s: Scratch) -> None:
    outside_hdf5(s)
    del h["data/demo_0/obs/ee_pos"]
    h["data/demo_0/obs/ee_pos"] = h5py.ExternalLink("../outside/ext.h5", "/ee_pos")


def _external_link_file(h: h5py.File, s: Scratch) -> None:
    ext = outside_hdf5(s)  # a link inside the folder, but the file it names is a link out
    os.symlink(ext, s.data / "inner.h5")
    h["data/demo_0/obs/extra"] = h5py.ExternalLink("inner.h5", "/ee_pos")


def _virtual(h: h5py.File, s: Scratch) -> None:
    ext = outside_hdf5(s)
    layout = h5py.VirtualLayout(shape=(40, 3), dtype="f8")
    layout[:] = h5py.VirtualSource(str(ext), "ee_pos", shape=(40, 3))
    del h["data/demo_0/obs/ee_pos"]
    h["data/demo_0/obs"].create_virtual_dataset("ee_pos", layout)


def _nan(h: h5py.File, s: Scratch) -> None:
    h["data/demo_0/obs/ee_pos"][5, 1] = np.nan


def _inf(h: h5py.File, s: Scratch) -> None:
    h["data/demo_0/actions"][3, 0] = np.inf


def _wrong_shape(h: h5py.File, s: Scratch) -> None:
    del h["data/demo_0/obs/ee_ori"]
    h["data/demo_0/obs/ee_ori"] = np.zeros((40, 5))


def _one_dimensional_actions(h: h5py.File, s: Scratch) -> None:
    del h["data/demo_0/actions"]
    h["data/demo_0/actions"] = np.zeros(40)


def _huge_dataset(h: h5py.File, s: Scratch) -> None:
    del h["data/demo_0/actions"]  # 56 GB declared, nothing written: the file stays small
    h["data/demo_0"].create_dataset("actions", shape=(10**9, 7), dtype="f8", chunks=(1024, 7))


def _object_dataset(h: h5py.File, s: Scratch) -> None:
    del h["data/demo_0/actions"]
    h["data/demo_0/actions"] = np.array([b"rm -rf", b"x"], dtype=object).astype(h5py.string_dtype())


def _image_bomb(h: h5py.File, s: Scratch) -> None:
    del h["data/demo_0/obs/agentview_rgb"]  # 40 frames of 100k x 100k declared, chunked: nothing written
    h["data/demo_0/obs"].create_dataset("agentview_rgb", shape=(40, 100_000, 100_000, 3), dtype="u1", chunks=True)


def _truncated_hdf5(s: Scratch) -> list[str]:
    path = libero_file(s.data / "demo.hdf5", n_demos=1)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    return segment_argv(path)


def _not_hdf5(s: Scratch) -> list[str]:
    path = s.data / "demo.hdf5"  # a pickle named like a demonstration file
    path.write_bytes(gadget_pickle(s.marker))
    return segment_argv(path)


def _hdf5_file_link(s: Scratch) -> list[str]:
    libero_file(s.outside / "demo.hdf5", n_demos=1)
    os.symlink(s.outside / "demo.hdf5", s.data / "demo.hdf5")
    return segment_argv(s.data / "demo.hdf5")


def _hdf5_folder_link(s: Scratch) -> list[str]:
    libero_file(s.outside / "demo.hdf5", n_demos=1)  # found by walking the folder: the link is not followed
    os.symlink(s.outside / "demo.hdf5", s.data / "demo.hdf5")
    return segment_argv(s.data)


def _trace_state_traversal(s: Scratch) -> list[str]:
    run = episode(s, state=True)
    edit_turn(run, state="../../outside/secret.png")
    return segment_argv(run)


def _trace_state_pickle(s: Scratch) -> list[str]:
    run = episode(s, state=True)
    (run / "states" / "turn_0001.npz").write_bytes(gadget_pickle(s.marker))
    return segment_argv(run)


def _trace_state_object_array(s: Scratch) -> list[str]:
    from tests.hostile import _Gadget

    run = episode(s, state=True)  # a real .npz whose member is a pickled object array
    meta = np.array(json.dumps({"mujoco": {"__array__": "mujoco", "list": True}}))
    np.savez(run / "states" / "turn_0001.npz", __json__=meta, mujoco=np.array([_Gadget(s.marker)], dtype=object))
    return segment_argv(run)


def _trace_state_nan(s: Scratch) -> list[str]:
    from waa.traces.states import save_state

    run = episode(s, state=True)
    save_state({"task": "robosuite/lift", "mujoco": [0.0, float("nan")]}, run / "states" / "turn_0001.npz")
    return segment_argv(run)


def _trace_canvas_link(s: Scratch) -> list[str]:
    run = episode(s)
    edit_turn(run, canvas="/" + str(s.secret).lstrip("/"))
    return segment_argv(run)


def _trace_turns_link(s: Scratch) -> list[str]:
    run = episode(s)
    (s.outside / "turns.jsonl").write_text((run / "turns.jsonl").read_text())
    (run / "turns.jsonl").unlink()
    os.symlink(s.outside / "turns.jsonl", run / "turns.jsonl")
    return segment_argv(run)


# ---------------------------------------------------------------------------------------------- learn
def _learn_library(spoil: Callable[[Path, Scratch], None]) -> Callable[[Scratch], list[str]]:
    def build(s: Scratch) -> list[str]:
        lib = library(s)
        spoil(lib, s)
        demo = libero_file(s.data / "demo.hdf5", n_demos=1)
        return ["skills", "learn", "--demos", str(demo), "--library", str(lib), *LEARN_MODEL]

    return build


def _learn_demo(spoil: Callable[[h5py.File, Scratch], None]) -> Callable[[Scratch], list[str]]:
    def build(s: Scratch) -> list[str]:
        lib = library(s)
        demo = libero_file(s.data / "demo.hdf5", n_demos=1)
        with h5py.File(demo, "a") as h:
            spoil(h, s)
        return ["skills", "learn", "--demos", str(demo), "--library", str(lib), *LEARN_MODEL]

    return build


def _learn_from(s: Scratch) -> list[str]:
    src = library(s)  # --from copies a library: a link in it would bring the secret into the new one
    os.symlink(s.secret, src / "stack" / "leak.png")
    demo = libero_file(s.data / "demo.hdf5", n_demos=1)
    new = s.data / "grown"
    return ["skills", "learn", "--demos", str(demo), "--library", str(new), "--from", str(src), *LEARN_MODEL]


def _tag_in_library(lib: Path, s: Scratch) -> None:
    replace_front(
        lib / "stack" / "SKILL.md", "version: 1", f'version: !!python/object/apply:os.system ["touch {s.marker}"]'
    )


def _link_in_library(lib: Path, s: Scratch) -> None:
    os.symlink(s.secret, lib / "pick_place" / "leak.png")


def _traversal_in_library(lib: Path, s: Scratch) -> None:
    valid_reference(lib)
    reference(lib, "../../../../outside/secret.png")


def _case(name: str, build: Callable, reason: str, expect_error: bool = True) -> HostileCase:
    REASONS[f"skills/{name}"] = reason
    return HostileCase(f"skills/{name}", build, expect_error)


#: Case name -> a fragment its error line must hold (empty for a case read in part, which prints no error).
REASONS: dict[str, str] = {}

CASES: list[HostileCase] = [
    # validate: links, paths named in front matter, YAML, images, calibrations, special files, sizes
    _case("validate-link-image", _link_image, "a link leading outside"),
    _case("validate-link-skill-folder", _link_skill_folder, "a link leading outside"),
    _case("validate-link-stray-file", _link_stray_file, "a link leading outside"),
    _case("validate-traversal-image", _named(image="../../../../outside/secret.png"), "'..' is refused"),
    _case("validate-absolute-image", _named(image="{secret}"), "absolute path is refused"),
    _case("validate-traversal-calibration", _named(cal="../../../../outside/secret.png"), "'..' is refused"),
    _case("validate-absolute-calibration", _named(cal="{outside}/cal.json"), "absolute path is refused"),
    _case(
        "validate-yaml-apply",
        _yaml("version: 1", 'version: !!python/object/apply:os.system ["touch {marker}"]'),
        "YAML tag '!!python/object/apply:os.system' is refused",
    ),
    _case(
        "validate-yaml-name",
        _yaml("version: 1", "version: !!python/name:os.system"),
        "YAML tag '!!python/name:os.system' is refused",
    ),
    _case("validate-yaml-local-tag", _yaml("version: 1", "version: !shell 1"), "YAML tag '!shell' is refused"),
    _case(
        "validate-yaml-alias-bomb",
        _yaml("version: 1\n", "version: 1\nb0: &b0 [x]\n" + _BOMB),
        "anchors and aliases are refused",
    ),
    _case("validate-yaml-deep", _yaml("version: 1", "version: " + "[" * 5000 + "]" * 5000), "nested more than"),
    _case("validate-yaml-nan", _yaml("version: 1", "version: 1\nprovenance_x: .nan"), "not a finite number"),
    _case("validate-huge-front-matter", _huge_front_matter, "over the limit"),
    _case("validate-truncated-png", _image(lambda: png_bytes()[:30]), "not a readable image"),
    _case("validate-corrupt-png", _image(lambda: b"\x89PNG\r\n\x1a\n" + os.urandom(64)), "not a readable image"),
    _case("validate-pickle-as-png", _image(lambda: gadget_pickle(Path("/nonexistent/marker"))), "not a readable image"),
    _case("validate-pixel-bomb-png", _image(pixel_bomb_png), "5000x5000 pixels, over the limit"),
    _case("validate-pil-bomb-png", _image(lambda: pixel_bomb_png(100_000)), "could be decompression bomb"),
    _case("validate-huge-png", _huge_image, "over the limit"),
    _case(
        "validate-nan-calibration",
        _calibration(lambda: json.dumps(calibration()).replace("8.0", "NaN", 1)),
        "NaN is not a finite number",
    ),
    _case(
        "validate-inf-calibration",
        _calibration(lambda: json.dumps(calibration()).replace("8.0", "1e999", 1)),
        "not a finite number",
    ),
    _case(
        "validate-k-not-3x3",
        _calibration(lambda: json.dumps(calibration(camera_K=[[8, 0, 4], [0, 8, 4]]))),
        "camera.K must be a 3x3 matrix",
    ),
    _case(
        "validate-pose-not-rigid",
        _calibration(lambda: json.dumps(calibration(camera_T_base_cam=(np.eye(4) * 3).tolist()))),
        "no rigid transform",
    ),
    _case(
        "validate-rect-strings",
        _calibration(lambda: json.dumps(calibration(rect=["0", "0", "8", "8"]))),
        "rect x must be a whole number",
    ),
    _case("validate-calibration-not-object", _calibration(lambda: "[1, 2, 3]"), "must be a JSON object"),
    _case("validate-fifo", _fifo, "neither a regular file nor a folder"),
    _case("history-link", _history_link, "a link leading outside"),
    _case("history-record-time", _history_record, "'created_at' must be a Unix time"),
    _case("history-record-edit", _history_edit, "edit.frames must be a list"),
    _case("validate-frozen-version-link", _frozen_link, "a link leading outside"),
    # capture: the episode's files and the library it writes into
    _case("capture-canvas-link", _capture_canvas_link, "a link leading outside"),
    _case("capture-canvas-traversal", _capture_canvas_traversal, "'..' is refused"),
    _case("capture-truncated-canvas", _capture_truncated_canvas, "not a readable image"),
    _case("capture-episode-json-link", _capture_header_link, "a link leading outside"),
    _case("capture-into-link", _capture_into_link, "a link leading outside"),
    _case("capture-sidecar-traversal", _capture_sidecar_traversal, "'..' is refused"),
    # segment: HDF5 files and episode folders
    _case("segment-hdf5-external-absolute", _hdf5(_external_absolute), "absolute path is refused"),
    _case("segment-hdf5-external-relative", _hdf5(_external_relative), "'..' is refused"),
    _case("segment-hdf5-external-to-link", _hdf5(_external_link_file), "a link leading outside"),
    _case("segment-hdf5-virtual-source", _hdf5(_virtual), "absolute path is refused"),
    _case("segment-hdf5-nan", _hdf5(_nan), "not finite"),
    _case("segment-hdf5-inf", _hdf5(_inf), "not finite"),
    _case("segment-hdf5-wrong-shape", _hdf5(_wrong_shape), "expected (T, 3)"),
    _case("segment-hdf5-1d-actions", _hdf5(_one_dimensional_actions), "expected (T, N)"),
    _case("segment-hdf5-huge-dataset", _hdf5(_huge_dataset), "over the limit"),
    _case("segment-hdf5-strings", _hdf5(_object_dataset), "not numbers"),
    _case("segment-hdf5-image-bomb", _hdf5(_image_bomb), "pixels, over"),
    _case("segment-hdf5-truncated", _truncated_hdf5, "not a readable HDF5 file"),
    _case("segment-hdf5-pickle", _not_hdf5, "not a readable HDF5 file"),
    _case("segment-hdf5-file-link", _hdf5_file_link, "a link leading outside"),
    _case("segment-hdf5-folder-link", _hdf5_folder_link, "holds no episode folder"),
    _case("segment-trace-state-traversal", _trace_state_traversal, "'..' is refused"),
    _case("segment-trace-state-pickle", _trace_state_pickle, "not a readable array file"),
    _case("segment-trace-state-object-array", _trace_state_object_array, "allow_pickle=False"),
    _case("segment-trace-state-nan", _trace_state_nan, "not finite"),
    _case("segment-trace-canvas-absolute", _trace_canvas_link, "absolute path is refused"),
    _case("segment-trace-turns-link", _trace_turns_link, "a link leading outside"),
    # learn: the library is loaded before any model call; a refused demonstration is skipped with a note
    _case("learn-library-yaml-tag", _learn_library(_tag_in_library), "YAML tag"),
    _case("learn-library-link", _learn_library(_link_in_library), "a link leading outside"),
    _case("learn-from-library-link", _learn_from, "a link leading outside"),
    _case("learn-library-traversal", _learn_library(_traversal_in_library), "'..' is refused"),
    _case("learn-demo-external-link", _learn_demo(_external_relative), "", expect_error=False),
    _case("learn-demo-nan", _learn_demo(_nan), "", expect_error=False),
]

preload()
