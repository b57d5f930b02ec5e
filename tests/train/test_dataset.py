"""`waa train`'s reading of an exported dataset: the rows and images of a real export, read as data."""

import json
import shutil

import pytest
from PIL import Image

from tests.train.hostile_cases import rewrite_images, template_dataset
from waa.traces.errors import RecordedDataError
from waa.train.dataset import load_split
from waa.train.encode import _rgb
from waa.train.errors import TrainConfigError


@pytest.fixture
def ds(tmp_path):
    """A fresh copy of a real export of a two-turn episode."""
    out = tmp_path / "ds"
    shutil.copytree(template_dataset(), out)
    return out


def test_rows_and_images_match_the_export(ds):
    """Every row of the train split comes back with its messages, target and the exported image's bytes."""
    rows = load_split(str(ds), "train")
    shared = json.loads((ds / "waa_pilot_train.json").read_text())
    assert len(rows) == len(shared) == 2
    for row, ex in zip(rows, shared, strict=True):
        assert row["images"] == [(ds / p).read_bytes() for p in ex["images"]]
        assert json.loads(row["messages"])[1]["content"][1] == {"type": "image"}
        assert row["target"].startswith("<tool_call>") and row["tool"] == "rotate_tcp_delta"
    assert [im.size for im in _rgb(rows[0]["images"])] == [Image.open(ds / shared[0]["images"][0]).size]


def test_an_image_stored_by_path_inside_the_dataset_is_read(ds):
    """A row written without image bytes gets the file its relative path names inside the dataset."""
    shared = json.loads((ds / "waa_pilot_train.json").read_text())
    names = iter([ex["images"][0] for ex in shared])
    rewrite_images(ds, lambda cell: [{"bytes": None, "path": next(names)}])
    rows = load_split(str(ds), "train")
    assert [r["images"] for r in rows] == [[(ds / ex["images"][0]).read_bytes()] for ex in shared]


def test_unknown_split_names_the_splits(ds):
    """An unknown split is a TrainConfigError listing the non-empty ones."""
    with pytest.raises(TrainConfigError, match="non-empty splits: train"):
        load_split(str(ds), "ood")


def test_a_missing_image_file_is_refused(ds):
    """A path-only image that does not exist is refused, naming the Arrow file and row."""
    rewrite_images(ds, lambda cell: [{"bytes": None, "path": "images/nowhere.png"}])
    with pytest.raises(RecordedDataError, match=r"row 0 image 0: .*nowhere.png: dataset image is missing"):
        load_split(str(ds), "train")


def test_train_runs_on_a_dataset_read_as_data(ds, tiny_model, tmp_path):
    """Two LoRA steps on the rows read by load_split: the collator decodes the checked image bytes."""
    from waa.train.config import TrainConfig
    from waa.train.trainer import train

    config = TrainConfig(dataset=str(ds), base_model=str(tiny_model), out=str(tmp_path / "a"), max_steps=2)
    summary = train(config)
    assert (summary.examples, summary.steps) == (2, 2) and summary.first_loss > 0
    assert (tmp_path / "a" / "adapter_model.safetensors").is_file()


def test_a_row_the_processor_cannot_encode_is_named(ds, tiny_model, tmp_path):
    """User text holding the image-pad token stops training with the example named, before --out is made."""
    import pyarrow as pa

    from waa.train.config import TrainConfig
    from waa.train.errors import TrainError
    from waa.train.trainer import train

    arrow = next((ds / "hf" / "train").glob("*.arrow"))
    table = pa.ipc.open_stream(pa.BufferReader(arrow.read_bytes())).read_all()
    messages = []
    for text in table.column("messages").to_pylist():
        m = json.loads(text)
        m[1]["content"][0]["text"] += " <|image_pad|>"  # one more image token than images: the processor raises
        messages.append(json.dumps(m))
    table = table.set_column(table.column_names.index("messages"), "messages", pa.array(messages, type=pa.string()))
    with pa.OSFile(str(arrow), "wb") as sink, pa.ipc.new_stream(sink, table.schema) as w:
        w.write_table(table)
    config = TrainConfig(dataset=str(ds), base_model=str(tiny_model), out=str(tmp_path / "a"), max_steps=1)
    with pytest.raises(TrainError, match=r"example \S+_t0001: cannot be encoded: ValueError"):
        train(config)
    assert not (tmp_path / "a").exists()
