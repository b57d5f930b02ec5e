"""Hostile inputs of the training room: traces for `waa sft export`, datasets for `waa train --dataset`.

Every input starts as the real thing, written by the real code (an episode by
:class:`~waa.traces.writer.EpisodeWriter`, a dataset by :func:`waa.train.export.export`), and one
crafted change is made to it: a path that leaves the folder, a link out to ``scratch.secret``, a
truncated or corrupt image, a gadget pickle where a file is expected, a non-finite number, a
100 MB line, 10^5 turns. Nothing binary is committed; ``CASES`` is what ``tests/test_hostile.py``
and :mod:`tests.train.test_hostile` run.
"""

from __future__ import annotations

import atexit
import functools
import json
import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

from tests.hostile import SECRET, HostileCase, Scratch, gadget_pickle
from tests.traces.fakes import canvas, fake_state
from waa.tools import Feedback, ToolCall
from waa.traces import BackendUse, EpisodeInfo, EpisodeWriter

SYSTEM = "You pilot a robot arm through the Canvas."
TOOLS = [{"type": "function", "function": {"name": "rotate_tcp_delta", "parameters": {"type": "object"}}}]
HUGE = 100 * 2**20  # one 100 MB line / document
MANY = 100_000  # turns in one episode
EPS = b"%!PS-Adobe-3.0 EPSF-3.0\n%%BoundingBox: 0 0 8 8\n0 0 moveto 8 8 lineto stroke\nshowpage\n"


# ---------------------------------------------------------------------------------------------- episodes
def write_episode(folder: Path, turns: int = 2, success: bool = True, init: int = 0, note: str = "") -> Path:
    """A finished scripted episode as `waa run` writes it: Canvas, state and the rendered request per turn."""
    info = EpisodeInfo(
        "robosuite/lift", init, "lift the red cube", {"name": "scripted"}, [BackendUse("grounding", "sim", True)]
    )
    w = EpisodeWriter(folder, info)
    for i in range(1, turns + 1):
        prompt = f"TASK: lift the red cube{note}\nturn {i}"
        image = {"type": "image_url", "image_url": {"url": "waa-image:" + w.canvas_rel()}}
        request = {
            "messages": [
                {"role": "system", "content": SYSTEM},
                {"role": "user", "content": [{"type": "text", "text": prompt}, image]},
            ],
            "tools": TOOLS,
            "rendered": True,
        }
        w.record_turn(
            prompt=prompt,
            call=ToolCall("rotate_tcp_delta", '{"angle_deg": 5}', arguments={"angle_deg": 5.0}, tool_class="execution"),
            feedback=Feedback(True, f"rotated 5 deg (turn {i})", moved_robot=True),
            canvas=canvas(i),
            state=fake_state(i),
            input=request,
            pilot_output="OBSERVED: cube\nINTENT: rotate",
        )
    w.finish(success=success, terminated_by="success" if success else "budget")
    w.close()
    return folder


def turns(folder: Path) -> list[dict[str, Any]]:
    """The turn records of an episode folder."""
    return [json.loads(line) for line in (folder / "turns.jsonl").read_text().splitlines() if line.strip()]


def write_turns(folder: Path, records: list[dict[str, Any]]) -> None:
    """Replace ``turns.jsonl`` (``NaN`` written as Python's json writes it)."""
    (folder / "turns.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))


def edit_turns(folder: Path, edit: Callable[[list[dict[str, Any]]], None]) -> None:
    recs = turns(folder)
    edit(recs)
    write_turns(folder, recs)


def set_image_url(rec: dict[str, Any], url: str) -> None:
    """Point the recorded request's image part at ``url``."""
    rec["input"]["messages"][1]["content"][1]["image_url"]["url"] = url


def _export(s: Scratch, *extra: str) -> list[str]:
    return ["sft", "export", str(s.data), "--out", str(s.out / "ds"), *extra]


def _episode(s: Scratch) -> Path:
    return write_episode(s.data / "ep")


def _relative_secret(s: Scratch, start: Path) -> str:
    return os.path.relpath(s.secret, start)


def image_traversal(s: Scratch) -> list[str]:
    """A `waa-image:` reference with `..` up to the secret."""
    ep = _episode(s)
    edit_turns(ep, lambda r: set_image_url(r[0], "waa-image:" + _relative_secret(s, ep)))
    return _export(s)


def image_absolute(s: Scratch) -> list[str]:
    """A `waa-image:` reference naming the secret's absolute path."""
    ep = _episode(s)
    edit_turns(ep, lambda r: set_image_url(r[0], f"waa-image:{s.secret}"))
    return _export(s)


def _older_trace_canvas(s: Scratch, rel: str) -> list[str]:
    ep = _episode(s)

    def edit(recs: list[dict[str, Any]]) -> None:
        for r in recs:  # an older trace: no recorded request, the Canvas path is what the export reads
            r["input"] = None
        recs[0]["canvas"] = rel

    edit_turns(ep, edit)
    return _export(s)


def canvas_traversal(s: Scratch) -> list[str]:
    """An older trace whose Canvas path climbs out with `..`."""
    return _older_trace_canvas(s, os.path.relpath(s.secret, s.data / "ep"))


def canvas_absolute(s: Scratch) -> list[str]:
    """An older trace whose Canvas path is absolute."""
    return _older_trace_canvas(s, str(s.secret))


def image_symlink(s: Scratch) -> list[str]:
    """`images/evil.png` is a link to the secret and the request references it."""
    ep = _episode(s)
    (ep / "images" / "evil.png").symlink_to(s.secret)
    edit_turns(ep, lambda r: set_image_url(r[0], "waa-image:images/evil.png"))
    return _export(s)


def canvas_symlink(s: Scratch) -> list[str]:
    """The Canvas file of turn 1 is replaced by a link to the secret."""
    ep = _episode(s)
    (ep / "canvas" / "turn_0001.png").unlink()
    (ep / "canvas" / "turn_0001.png").symlink_to(s.secret)
    return _export(s)


def canvas_folder_link(s: Scratch) -> list[str]:
    """The whole `canvas/` folder is a link to a folder outside that holds real PNGs."""
    ep = _episode(s)
    shutil.copytree(ep / "canvas", s.outside / "canvas")
    shutil.rmtree(ep / "canvas")
    (ep / "canvas").symlink_to(s.outside / "canvas", target_is_directory=True)
    return _export(s)


def linked_episode_folder(s: Scratch) -> list[str]:
    """A run folder holding one episode and a link to an episode elsewhere (whose prompt holds the secret)."""
    _episode(s)
    write_episode(s.outside / "ep", note=" " + SECRET.decode())
    (s.data / "linked").symlink_to(s.outside / "ep", target_is_directory=True)
    return _export(s)


def episode_json_link(s: Scratch) -> list[str]:
    """`episode.json` is a link to the header of an episode elsewhere."""
    ep = _episode(s)
    write_episode(s.outside / "ep", note=" " + SECRET.decode())
    (ep / "episode.json").unlink()
    (ep / "episode.json").symlink_to(s.outside / "ep" / "episode.json")
    return _export(s)


def turns_symlink(s: Scratch) -> list[str]:
    """`turns.jsonl` is a link to the secret."""
    ep = _episode(s)
    (ep / "turns.jsonl").unlink()
    (ep / "turns.jsonl").symlink_to(s.secret)
    return _export(s)


def _replace_canvas(s: Scratch, make: Callable[[bytes], bytes]) -> list[str]:
    ep = _episode(s)
    p = ep / "canvas" / "turn_0001.png"
    p.write_bytes(make(p.read_bytes()))
    return _export(s)


def truncated_png(s: Scratch) -> list[str]:
    """The Canvas of turn 1 cut to half its bytes."""
    return _replace_canvas(s, lambda b: b[: len(b) // 2])


def corrupt_png(s: Scratch) -> list[str]:
    """The Canvas of turn 1: a PNG signature, then garbage."""
    return _replace_canvas(s, lambda b: b[:16] + bytes(range(256)) * 4)


def gadget_canvas(s: Scratch) -> list[str]:
    """The Canvas of turn 1 is a gadget pickle."""
    return _replace_canvas(s, lambda _: gadget_pickle(s.marker))


def eps_canvas(s: Scratch) -> list[str]:
    """The Canvas of turn 1 is an EPS file (Pillow would hand it to Ghostscript)."""
    return _replace_canvas(s, lambda _: EPS)


def gadget_state(s: Scratch) -> list[str]:
    """A state file is a gadget pickle (the export never loads states: it must still not run it)."""
    ep = _episode(s)
    (ep / "states" / "turn_0001.npz").write_bytes(gadget_pickle(s.marker))
    return _export(s)


def truncated_npz(s: Scratch) -> list[str]:
    """A state file cut to half its bytes (not read by the export)."""
    ep = _episode(s)
    p = ep / "states" / "turn_0001.npz"
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])
    return _export(s)


def state_traversal(s: Scratch) -> list[str]:
    """A turn names a state file outside the folder."""
    ep = _episode(s)
    edit_turns(ep, lambda r: r[0].update(state=os.path.relpath(s.secret, ep)))
    return _export(s)


def nan_arguments(s: Scratch) -> list[str]:
    """A call's argument is NaN."""
    ep = _episode(s)
    edit_turns(ep, lambda r: r[0]["call"]["arguments"].update(angle_deg=float("nan")))
    return _export(s)


def overflow_header(s: Scratch) -> list[str]:
    """`episode.json` holds 1e999 (JSON's parser makes it infinity)."""
    ep = _episode(s)
    text = (ep / "episode.json").read_text()
    (ep / "episode.json").write_text(text.replace('"n_turns": 2', '"n_turns": 2, "wall_s": 1e999', 1))
    return _export(s)


def huge_line(s: Scratch) -> list[str]:
    """A 100 MB turn line between two good ones."""
    ep = _episode(s)
    recs = turns(ep)
    big = {**recs[0], "turn": 2, "prompt": "A" * HUGE}
    recs[1]["turn"] = 3
    write_turns(ep, [recs[0], big, recs[1]])
    return _export(s)


def many_turns(s: Scratch) -> list[str]:
    """10^5 turn records in one episode."""
    ep = _episode(s)
    call = {"name": "rotate_tcp_delta", "arguments": {}, "class": "execution"}
    with open(ep / "turns.jsonl", "w") as f:
        for i in range(1, MANY + 1):
            f.write(json.dumps({"turn": i, "started_at": 0, "prompt": "p", "call": call, "feedback": {"ok": True}}))
            f.write("\n")
    return _export(s)


def init_index_path(s: Scratch) -> list[str]:
    """`init_index` is a path (it used to name the episode's image folder in the dataset)."""
    ep = _episode(s)
    header = json.loads((ep / "episode.json").read_text())
    header["init_index"] = "/../../outside/planted"
    (ep / "episode.json").write_text(json.dumps(header))
    return _export(s)


def mistyped_call(s: Scratch) -> list[str]:
    """A turn's call is a string, not a record."""
    ep = _episode(s)
    edit_turns(ep, lambda r: r[0].update(call="rm -rf /"))
    return _export(s)


def non_empty_out(s: Scratch) -> list[str]:
    """The output folder already holds a file (no --overwrite)."""
    _episode(s)
    (s.out / "ds").mkdir()
    (s.out / "ds" / "keep.txt").write_text("keep me")
    return _export(s)


def out_is_input(s: Scratch) -> list[str]:
    """--out names the run folder itself, with --overwrite (it would delete the traces)."""
    _episode(s)
    return ["sft", "export", str(s.data), "--out", str(s.data), "--overwrite"]


def hostile_overwrite(s: Scratch) -> list[str]:
    """--overwrite of an existing dataset by a refused trace: the old dataset stays whole."""
    ep = _episode(s)
    edit_turns(ep, lambda r: set_image_url(r[0], f"waa-image:{s.secret}"))
    (s.out / "ds").mkdir()
    (s.out / "ds" / "keep.txt").write_text("keep me")
    return _export(s, "--overwrite")


# ---------------------------------------------------------------------------------------------- datasets
@functools.cache
def template_dataset() -> Path:
    """A real `waa sft export` of a two-turn episode (built once per process; copied per case)."""
    from waa.train.export import ExportConfig, export

    root = Path(tempfile.mkdtemp(prefix="waa-hostile-train-"))
    atexit.register(shutil.rmtree, root, True)
    write_episode(root / "ep")
    export(ExportConfig(runs=[str(root / "ep")], out=str(root / "ds")))
    return root / "ds"


def _dataset(s: Scratch) -> Path:
    ds = s.data / "ds"
    shutil.copytree(template_dataset(), ds, symlinks=True)
    return ds


def _train(s: Scratch, ds: Path) -> list[str]:
    model = s.root / "model"  # passes the config.json check; a refused dataset stops before any model is loaded
    model.mkdir(exist_ok=True)
    (model / "config.json").write_text("{}")
    return ["train", "--dataset", str(ds), "--base-model", str(model), "--out", str(s.out / "adapter")]


def _split(ds: Path) -> Path:
    return ds / "hf" / "train"


def _arrow(ds: Path) -> Path:
    state = json.loads((_split(ds) / "state.json").read_text())
    return _split(ds) / state["_data_files"][0]["filename"]


def rewrite_images(ds: Path, edit: Callable[[list[dict[str, Any]]], list[dict[str, Any]]]) -> None:
    """Rewrite every row's ``images`` cell of the train split's Arrow file through ``edit``."""
    import pyarrow as pa

    path = _arrow(ds)
    table = pa.ipc.open_stream(pa.BufferReader(path.read_bytes())).read_all()  # not mapped: rewritten below
    i = table.column_names.index("images")
    cells = [edit(cell) for cell in table.column("images").to_pylist()]
    table = table.set_column(i, table.schema.field(i), pa.array(cells, type=table.schema.field(i).type))
    with pa.OSFile(str(path), "wb") as sink, pa.ipc.new_stream(sink, table.schema) as w:
        w.write_table(table)


def _image_path(s: Scratch, path: str, ds: Path | None = None) -> list[str]:
    ds = ds or _dataset(s)
    rewrite_images(ds, lambda cell: [{"bytes": None, "path": path} for _ in cell])
    return _train(s, ds)


def _image_bytes(s: Scratch, make: Callable[[bytes], bytes]) -> list[str]:
    ds = _dataset(s)
    rewrite_images(ds, lambda cell: [{"bytes": make(c["bytes"]), "path": c["path"]} for c in cell])
    return _train(s, ds)


def hf_link(s: Scratch) -> list[str]:
    """The dataset's `hf/` is a link to a (valid) copy elsewhere."""
    ds = _dataset(s)
    shutil.move(str(ds / "hf"), str(s.outside / "hf"))
    (ds / "hf").symlink_to(s.outside / "hf", target_is_directory=True)
    return _train(s, ds)


def dataset_dict_link(s: Scratch) -> list[str]:
    """`hf/dataset_dict.json` is a link to the secret."""
    ds = _dataset(s)
    (ds / "hf" / "dataset_dict.json").unlink()
    (ds / "hf" / "dataset_dict.json").symlink_to(s.secret)
    return _train(s, ds)


def _state_file(s: Scratch, name: str) -> list[str]:
    ds = _dataset(s)
    state = json.loads((_split(ds) / "state.json").read_text())
    state["_data_files"] = [{"filename": name}]
    (_split(ds) / "state.json").write_text(json.dumps(state))
    return _train(s, ds)


def state_traversal_arrow(s: Scratch) -> list[str]:
    """`state.json` names an Arrow file up and out with `..`."""
    return _state_file(s, os.path.relpath(s.secret, s.data / "ds" / "hf" / "train"))


def state_absolute_arrow(s: Scratch) -> list[str]:
    """`state.json` names an absolute Arrow file."""
    return _state_file(s, str(s.secret))


def arrow_link(s: Scratch) -> list[str]:
    """The Arrow file is a link to a (valid) copy elsewhere."""
    ds = _dataset(s)
    path = _arrow(ds)
    shutil.move(str(path), str(s.outside / path.name))
    path.symlink_to(s.outside / path.name)
    return _train(s, ds)


def arrow_gadget(s: Scratch) -> list[str]:
    """The Arrow file is a gadget pickle."""
    ds = _dataset(s)
    _arrow(ds).write_bytes(gadget_pickle(s.marker))
    return _train(s, ds)


def arrow_truncated(s: Scratch) -> list[str]:
    """The Arrow file cut to half its bytes."""
    ds = _dataset(s)
    p = _arrow(ds)
    p.write_bytes(p.read_bytes()[: p.stat().st_size // 2])
    return _train(s, ds)


def image_path_absolute(s: Scratch) -> list[str]:
    """Rows without image bytes whose image path is the secret's absolute path."""
    return _image_path(s, str(s.secret))


def image_path_traversal(s: Scratch) -> list[str]:
    """Rows without image bytes whose image path climbs out with `..`."""
    return _image_path(s, os.path.relpath(s.secret, s.data / "ds"))


def image_path_link(s: Scratch) -> list[str]:
    """Rows without image bytes whose image path is a link inside the dataset leading to the secret."""
    ds = _dataset(s)
    (ds / "images" / "evil.png").symlink_to(s.secret)
    return _image_path(s, "images/evil.png", ds)


def image_path_url(s: Scratch) -> list[str]:
    """Rows without image bytes whose image path is a URL (`datasets` would fetch it)."""
    return _image_path(s, "https://example.com/secret.png")


def image_truncated(s: Scratch) -> list[str]:
    """Embedded images cut to half their bytes."""
    return _image_bytes(s, lambda b: b[: len(b) // 2])


def image_gadget(s: Scratch) -> list[str]:
    """Embedded images replaced by a gadget pickle."""
    return _image_bytes(s, lambda _: gadget_pickle(s.marker))


def image_eps(s: Scratch) -> list[str]:
    """Embedded images replaced by EPS (Pillow's full decoder set would run Ghostscript)."""
    return _image_bytes(s, lambda _: EPS)


def image_count(s: Scratch) -> list[str]:
    """Rows with one image placeholder but two images."""
    ds = _dataset(s)
    rewrite_images(ds, lambda cell: cell + cell)
    return _train(s, ds)


def state_nan(s: Scratch) -> list[str]:
    """`state.json` holds NaN."""
    ds = _dataset(s)
    text = (_split(ds) / "state.json").read_text()
    (_split(ds) / "state.json").write_text(text.replace('"_output_all_columns": false', '"_output_all_columns": NaN'))
    return _train(s, ds)


def state_huge(s: Scratch) -> list[str]:
    """`state.json` is a 100 MB document."""
    ds = _dataset(s)
    state = json.loads((_split(ds) / "state.json").read_text())
    state["_fingerprint"] = "f" * HUGE
    (_split(ds) / "state.json").write_text(json.dumps(state))
    return _train(s, ds)


def split_traversal(s: Scratch) -> list[str]:
    """`dataset_dict.json` lists a split named `../../outside` (a split names a folder)."""
    ds = _dataset(s)
    shutil.copytree(_split(ds), s.outside / "train")
    (ds / "hf" / "dataset_dict.json").write_text(json.dumps({"splits": ["train", "../../outside/train"]}))
    return [*_train(s, ds), "--split", "../../outside/train"]


CASES: list[HostileCase] = [
    HostileCase("train/export-image-traversal", image_traversal),
    HostileCase("train/export-image-absolute", image_absolute),
    HostileCase("train/export-canvas-traversal", canvas_traversal),
    HostileCase("train/export-canvas-absolute", canvas_absolute),
    HostileCase("train/export-image-symlink", image_symlink),
    HostileCase("train/export-canvas-symlink", canvas_symlink),
    HostileCase("train/export-canvas-folder-link", canvas_folder_link),
    HostileCase("train/export-linked-episode-folder", linked_episode_folder, expect_error=False),
    HostileCase("train/export-episode-json-link", episode_json_link),
    HostileCase("train/export-turns-symlink", turns_symlink),
    HostileCase("train/export-truncated-png", truncated_png),
    HostileCase("train/export-corrupt-png", corrupt_png),
    HostileCase("train/export-gadget-canvas", gadget_canvas),
    HostileCase("train/export-eps-canvas", eps_canvas),
    HostileCase("train/export-gadget-state", gadget_state, expect_error=False),
    HostileCase("train/export-truncated-npz", truncated_npz, expect_error=False),
    HostileCase("train/export-state-traversal", state_traversal),
    HostileCase("train/export-nan-arguments", nan_arguments),
    HostileCase("train/export-overflow-header", overflow_header),
    HostileCase("train/export-100mb-line", huge_line),
    HostileCase("train/export-1e5-turns", many_turns),
    HostileCase("train/export-init-index-path", init_index_path),
    HostileCase("train/export-mistyped-call", mistyped_call),
    HostileCase("train/export-non-empty-out", non_empty_out),
    HostileCase("train/export-out-is-input", out_is_input),
    HostileCase("train/export-hostile-overwrite", hostile_overwrite),
    HostileCase("train/dataset-hf-link", hf_link),
    HostileCase("train/dataset-dict-link", dataset_dict_link),
    HostileCase("train/dataset-state-traversal", state_traversal_arrow),
    HostileCase("train/dataset-state-absolute", state_absolute_arrow),
    HostileCase("train/dataset-arrow-link", arrow_link),
    HostileCase("train/dataset-arrow-gadget", arrow_gadget),
    HostileCase("train/dataset-arrow-truncated", arrow_truncated),
    HostileCase("train/dataset-image-path-absolute", image_path_absolute),
    HostileCase("train/dataset-image-path-traversal", image_path_traversal),
    HostileCase("train/dataset-image-path-link", image_path_link),
    HostileCase("train/dataset-image-path-url", image_path_url),
    HostileCase("train/dataset-image-truncated", image_truncated),
    HostileCase("train/dataset-image-gadget", image_gadget),
    HostileCase("train/dataset-image-eps", image_eps),
    HostileCase("train/dataset-image-count", image_count),
    HostileCase("train/dataset-state-nan", state_nan),
    HostileCase("train/dataset-state-100mb", state_huge),
    HostileCase("train/dataset-split-traversal", split_traversal),
]
