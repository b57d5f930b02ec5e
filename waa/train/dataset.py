"""The ``hf/`` copy of a ``waa sft export`` dataset, read for ``waa train`` through the resolver.

A dataset may come from elsewhere, so it is read as data, never through ``datasets.load_from_disk``
(which follows whatever file names ``state.json`` lists, and decodes an image column by opening
the path a row names, with every decoder Pillow has):

* ``hf/dataset_dict.json`` (the splits) and ``hf/<split>/state.json`` (the Arrow files) are
  JSON read bounded with finite numbers; every file they name is resolved inside the dataset
  folder (relative, no ``..``, no link out);
* the Arrow files are read with pyarrow's IPC reader (data only) and their schema checked
  against the columns an export writes;
* each image is the bytes embedded in its row, or (a row written without them) the file its
  ``path`` names, resolved inside the dataset folder; either way it must decode as a PNG,
  JPEG or WebP image within the pixel limit. The rows handed to the trainer hold these checked
  bytes, which :func:`waa.train.encode.encode_row` decodes through the same restricted decoder.
"""

from __future__ import annotations

from typing import Any

from waa.traces.errors import RecordedDataError
from waa.traces.recorded import DEFAULT_LIMITS, ReadLimits, RecordedFolder, decode_image, loads_json
from waa.train.errors import TrainConfigError

HF_DIR = "hf"
DICT_FILE = "dataset_dict.json"
STATE_FILE = "state.json"

#: Text columns the trainer reads (the others are carried along as metadata).
_TEXT = ("id", "messages", "tools", "target")
#: Every column of an export with its Arrow type test (see :data:`waa.train.hf.COLUMNS`).
_COLUMNS = {
    "id": "string",
    "messages": "string",
    "tools": "string",
    "images": "images",
    "target": "string",
    "call": "string",
    "tool": "string",
    "split": "string",
    "task": "string",
    "init": "int",
    "turn": "int",
    "episode": "string",
    "pilot": "string",
    "privileged": "bool",
    "recovery": "string",
    "input_source": "string",
    "rendered": "bool",
}


def _type_ok(t: Any, kind: str) -> bool:
    import pyarrow as pa

    if kind == "string":
        return pa.types.is_string(t) or pa.types.is_large_string(t) or pa.types.is_null(t)
    if kind == "int":
        return pa.types.is_integer(t)
    if kind == "bool":
        return pa.types.is_boolean(t)
    if not (pa.types.is_list(t) or pa.types.is_large_list(t)):
        return False
    item = t.value_type
    if not pa.types.is_struct(item) or {item.field(i).name for i in range(item.num_fields)} != {"bytes", "path"}:
        return False
    return _binary(item.field("bytes").type) and _type_ok(item.field("path").type, "string")


def _binary(t: Any) -> bool:
    import pyarrow as pa

    return pa.types.is_binary(t) or pa.types.is_large_binary(t) or pa.types.is_null(t)


def splits(dataset: RecordedFolder) -> list[str]:
    """The non-empty splits of a dataset folder (``hf/dataset_dict.json``)."""
    hf = dataset.subfolder(HF_DIR)
    d = hf.read_json(DICT_FILE, "split list")
    names = d.get("splits") if isinstance(d, dict) else None
    if not isinstance(names, list) or not all(isinstance(s, str) for s in names):
        raise RecordedDataError(f"{hf.name(DICT_FILE)}: 'splits' must be a list of split names")
    return names


def _arrow_files(split: RecordedFolder) -> list[str]:
    where = split.name(STATE_FILE)
    state = split.read_json(STATE_FILE, "split state")
    files = state.get("_data_files") if isinstance(state, dict) else None
    if not isinstance(files, list) or not files:
        raise RecordedDataError(f"{where}: '_data_files' must list the split's Arrow files")
    names = []
    for f in files:
        name = f.get("filename") if isinstance(f, dict) else None
        if not isinstance(name, str):
            raise RecordedDataError(f"{where}: each '_data_files' entry needs a 'filename'")
        names.append(name)
    return names


def _read_table(split: RecordedFolder, name: str) -> Any:
    """One Arrow file of a split (IPC stream, as ``datasets`` writes it), its schema checked."""
    import pyarrow as pa

    try:
        real = split.file(name, "split data file")
    except RecordedDataError as e:
        raise RecordedDataError(f"{split.name(STATE_FILE)}: '_data_files' names {e}") from None
    where = split.name(name)
    try:
        # Read into memory, not memory-mapped: a file truncated meanwhile must fail as an error, not SIGBUS.
        with pa.OSFile(str(real)) as source:
            table = pa.ipc.open_stream(source).read_all()
        table.validate(full=True)
    except (pa.ArrowException, OSError, ValueError) as e:
        raise RecordedDataError(f"{where}: not a readable Arrow file: {e}") from None
    for column, kind in _COLUMNS.items():
        if column not in table.column_names:
            raise RecordedDataError(f"{where}: column {column!r} is missing (not a `waa sft export` dataset)")
        if not _type_ok(table.schema.field(column).type, kind):
            raise RecordedDataError(f"{where}: column {column!r} has type {table.schema.field(column).type}")
    return table


def _image(dataset: RecordedFolder, item: dict[str, Any], where: str) -> bytes:
    """The checked bytes of one image cell: embedded, or the file its path names inside the dataset."""
    data, path = item.get("bytes"), item.get("path")
    if data is not None:
        decode_image(data, where if not path else f"{where} ({path})", dataset.limits)
        return data
    if path is None:
        raise RecordedDataError(f"{where}: an image with neither bytes nor a path")
    try:
        return dataset.image_bytes(path, "dataset image")
    except RecordedDataError as e:
        raise RecordedDataError(f"{where}: {e}") from None


def _message_ok(m: Any) -> bool:
    """A message as an export writes it: a role, and text or a list of text / image parts."""
    if not isinstance(m, dict) or not isinstance(m.get("role"), str):
        return False
    content = m.get("content")
    if isinstance(content, str):
        return True
    return isinstance(content, list) and all(
        isinstance(p, dict)
        and (p.get("type") == "image" or (p.get("type") == "text" and isinstance(p.get("text"), str)))
        for p in content
    )


def _check_row(row: dict[str, Any], where: str, limits: ReadLimits) -> None:
    """The columns the trainer parses: JSON messages / tools, a text target, one image per placeholder."""
    for column in _TEXT:
        if not isinstance(row.get(column), str):
            raise RecordedDataError(f"{where}: {column} must be text")
    messages = loads_json(row["messages"], f"{where}: messages")
    if not isinstance(messages, list) or not all(_message_ok(m) for m in messages):
        raise RecordedDataError(
            f"{where}: messages must be a list of {{role, content}} objects, content text or text / image parts"
        )
    tools = loads_json(row["tools"], f"{where}: tools") if row["tools"] else []
    if not isinstance(tools, list) or not all(isinstance(t, dict) for t in tools):
        raise RecordedDataError(f"{where}: tools must be a list of objects")
    placeholders = sum(
        1 for m in messages if isinstance(m["content"], list) for p in m["content"] if p["type"] == "image"
    )
    if placeholders != len(row["images"]):
        raise RecordedDataError(f"{where}: {placeholders} image placeholders but {len(row['images'])} images")
    if len(row["images"]) > limits.image_refs:
        raise RecordedDataError(f"{where}: more than {limits.image_refs} images in one example; refused")


def load_split(dataset: str, split: str, limits: ReadLimits = DEFAULT_LIMITS) -> Any:
    """The rows of ``split`` as a ``datasets.Dataset`` whose ``images`` are checked image bytes.

    Raises:
        TrainConfigError: If the split is unknown or empty.
        RecordedDataError: ``FILE: reason`` for anything of the dataset refused (see the module docstring).
    """
    from datasets import Dataset, Features, List, Value

    root = RecordedFolder(dataset, limits)
    names = splits(root)
    if split not in names:
        raise TrainConfigError(
            f"split {split!r} of {dataset} is empty or unknown (non-empty splits: {', '.join(names) or 'none'})"
        )
    folder = root.subfolder(f"{HF_DIR}/{split}")
    columns: dict[str, list[Any]] = {c: [] for c in _COLUMNS}
    for name in _arrow_files(folder):
        table = _read_table(folder, name)
        for i, row in enumerate(table.select(list(_COLUMNS)).to_pylist()):
            where = f"{folder.name(name)}: row {i}"
            _check_row(row, where, limits)
            row["images"] = [_image(root, item, f"{where} image {k}") for k, item in enumerate(row["images"])]
            for c in _COLUMNS:
                columns[c].append(row[c])
    if not columns["id"]:
        raise TrainConfigError(f"split {split!r} of {dataset} has no rows")
    text = Value("string")
    kinds = {"string": text, "int": Value("int32"), "bool": Value("bool"), "images": List(Value("binary"))}
    features = Features({c: kinds[k] for c, k in _COLUMNS.items()})
    return Dataset.from_dict(columns, features=features)
