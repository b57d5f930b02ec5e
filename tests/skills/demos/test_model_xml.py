"""The model XML of a robosuite demonstration: re-pointed to installed assets, or refused, before MuJoCo sees it."""

import re
import xml.etree.ElementTree as ET

import h5py
import pytest

from waa.skills.demos.model_xml import asset_roots, checked_model_xml
from waa.traces.errors import RecordedDataError


@pytest.fixture(scope="module")
def recorded_xml(robosuite_file):
    """The model_file robosuite's collection wrapper stored."""
    with h5py.File(robosuite_file) as h:
        return h["data/demo_1"].attrs["model_file"]


def _files(xml):
    return [v for el in ET.fromstring(xml).iter() for k, v in el.attrib.items() if k.startswith("file")]


def test_every_file_is_an_installed_asset_even_from_another_machine(recorded_xml):
    """Paths of the machine that recorded it (here moved under /elsewhere) are re-pointed to our installed assets."""
    moved = re.sub(r'file="[^"]*/site-packages/', 'file="/elsewhere/lib/site-packages/', recorded_xml)
    assert "/elsewhere/" in moved
    roots = asset_roots()
    files = _files(checked_model_xml(moved, "demo.hdf5:data/demo_1 model_file"))
    assert len(files) > 10
    assert all(any(str(f).startswith(str(r)) for r in roots) for f in files)
    assert 'meshdir="' not in checked_model_xml(moved, "x")


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (lambda x: x.replace("link0.stl", "../../../etc/secret.stl"), "names the file .*secret.stl'.*no installed"),
        (lambda x: "<!DOCTYPE m [<!ENTITY a 'b'>]>" + x, "declares a DOCTYPE or entities"),
        (lambda x: x.replace("<worldbody>", '<include file="/etc/passwd"/><worldbody>', 1), "<include> element"),
        (lambda x: x.replace("<mujoco", "<mujo", 1).replace("</mujoco>", "</mujo>"), "root is <mujo>"),
        (lambda x: x[: len(x) // 2], "does not parse"),
    ],
    ids=["unknown-asset", "doctype", "include", "root", "truncated"],
)
def test_a_model_that_names_other_files_or_is_no_model_is_refused(recorded_xml, edit, match):
    """One line naming the demonstration and the reason; nothing is loaded."""
    with pytest.raises(RecordedDataError, match=f"^demo.hdf5:data/demo_1 model_file.*{match}"):
        checked_model_xml(edit(recorded_xml), "demo.hdf5:data/demo_1 model_file")


def test_a_file_attribute_outside_an_asset_is_refused(recorded_xml):
    """Only meshes, textures, height fields and skins may name a file."""
    xml = recorded_xml.replace("<worldbody>", '<worldbody><body name="x" file="a.stl"/>', 1)
    with pytest.raises(RecordedDataError, match=r"<body file=...> names a file; only assets may"):
        checked_model_xml(xml, "w")
