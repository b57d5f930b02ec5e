"""Tests for session snapshots: a JSON document plus arrays, round-tripped exactly, every bad field refused."""

import copy
import json

import numpy as np
import pytest

from waa.harness import Harness
from waa.harness.snapshot import SessionSnapshotError, decode_session, restore_session, save_session
from waa.world import make_world


@pytest.fixture(scope="module")
def saved():
    """A lift scene after a region, a point, grasp seeds and a pending grasp action: ``(harness, doc, arrays)``."""
    world = make_world("robosuite/lift", 3)
    h = Harness(world)
    h.build_canvas()
    for name, args in [
        ("detect_region", {"query": "red cube"}),
        ("locate_point", {"query": "red cube"}),
        ("propose_grasps", {"region_id": "region_1"}),
        ("preview_grasp", {"seed_id": "seed_3"}),
    ]:
        _, fb = h.call(name, args)
        assert fb.ok, fb.message
    h.build_canvas()  # the Contact-view memory
    doc, arrays = save_session(h)
    yield h, json.loads(json.dumps(doc, allow_nan=False)), arrays  # through JSON text, as on disk
    h.close()
    world.close()


def test_document_is_plain_json_with_arrays_apart(saved):
    """The document holds only JSON types; the point clouds and the mask travel in the arrays."""
    _, doc, arrays = saved
    assert doc["format"] == "waa-session" and doc["version"] == 1
    kinds = [r["kind"] for r in doc["references"]["records"]]
    assert kinds[:3] == ["region", "point", "seed"] and "action" in kinds
    region = doc["references"]["records"][0]["payload"]
    assert arrays[region["points"]["$array"]].shape[1] == 3 and arrays[region["mask"]["$array"]].dtype == bool


def test_round_trip_restores_every_reference_and_the_view_memory(saved):
    """Restoring gives the same ids, statuses, points, seeds and Contact views; the action is planned again."""
    h, doc, arrays = saved
    before = {r.id: r for r in h.references.records()}
    views = h.workspace.previous_views
    restore_session(h, decode_session(doc, arrays))
    after = {r.id: r for r in h.references.records()}
    assert list(after) == list(before)
    assert [r.status for r in after.values()] == [r.status for r in before.values()]
    np.testing.assert_array_equal(after["region_1"].payload.points, before["region_1"].payload.points)
    np.testing.assert_array_equal(after["seed_3"].payload.position, before["seed_3"].payload.position)
    pending = h.references.pending_action()
    assert pending is not None and pending.payload.feasibility.ok
    np.testing.assert_allclose(pending.payload.position, before[pending.id].payload.position)
    np.testing.assert_array_equal(h.workspace.previous_views.front.T_base_cam, views.front.T_base_cam)
    assert h.references.next_id == max(int(i.split("_")[1]) for i in after) + 1


def _broken(doc, path, value):
    d = copy.deepcopy(doc)
    target = d
    for k in path[:-1]:
        target = target[k]
    if value is KeyError:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return d


REGION = ("references", "records", 0, "payload")


@pytest.mark.parametrize(
    "path,value,match",
    [
        (("format",), "pickle", r"format: is not a waa-session"),
        (("version",), 99, r"version: this waa reads version 1"),
        ((*REGION, "centroid"), [0.1, float("nan"), 0.2], r"centroid: holds a number that is not finite"),
        ((*REGION, "centroid"), [0.1, 0.2], r"centroid: must have shape \(3,\)"),
        ((*REGION, "view", "K"), [[1, 0], [0, 1]], r"view.K: must have shape \(3, 3\)"),
        ((*REGION, "view", "T_base_cam"), np.diag([1, 1, -1, 1]).tolist(), r"view: .*proper rotation"),
        ((*REGION, "query"), KeyError, r"payload.query: is missing"),
        ((*REGION, "privileged"), "yes", r"privileged: must be true or false"),
        ((*REGION, "points"), {"$array": "../../etc/passwd"}, r"names array .* which the .npz file does not hold"),
        (("references", "records", 0, "kind"), "gadget", r"kind: must be one of"),
        (("references", "records", 0, "id"), "os.system", r"id: must look like region_<n>"),
        (("references", "next"), 1, r"references.next: must be above every record's number"),
        (("skill", "skill_guidance"), {"$type": "os.system"}, r"skill.skill_guidance: must be null, a string"),
        (("focus_point",), [1e400, 0, 0], r"focus_point: holds a number that is not finite"),
    ],
)
def test_a_bad_field_is_refused_with_its_name(saved, path, value, match):
    """Wrong types, shapes, non-finite numbers, unknown kinds and dangling array names are refused, naming the field."""
    _, doc, arrays = saved
    with pytest.raises(SessionSnapshotError, match=match):
        decode_session(_broken(doc, path, value), arrays)


@pytest.mark.parametrize(
    "change,match",
    [
        (lambda a, k: a.__setitem__(k, a[k].astype(np.int64)), r"must be float \(N, 3\), got int64"),
        (lambda a, k: a.__setitem__(k, a[k][:, :2]), r"must be float \(N, 3\)"),
        (lambda a, k: a[k].__setitem__((0, 0), np.inf), r"holds numbers that are not finite"),
    ],
)
def test_a_bad_array_is_refused(saved, change, match):
    """An array of the wrong dtype or shape, or holding inf, is refused naming the field and the array."""
    _, doc, arrays = saved
    arrays = {k: v.copy() for k, v in arrays.items()}
    change(arrays, doc["references"]["records"][0]["payload"]["points"]["$array"])
    with pytest.raises(SessionSnapshotError, match=match):
        decode_session(doc, arrays)


def test_a_non_object_document_is_refused():
    """A document that is a list or a string is refused before anything is read from it."""
    with pytest.raises(SessionSnapshotError, match=r"session: must be an object, got list"):
        decode_session([], {})


def test_the_names_a_pilot_reads_survive_a_branch(saved):
    """What messages call a region, a point and each look-alike comes back after a round trip."""
    h, doc, arrays = saved
    before = {r.id: r.payload for r in h.references.records() if r.kind in ("region", "point")}
    state = decode_session(doc, arrays)
    after = {r.id: r.payload for r in state.references if r.kind in ("region", "point")}
    assert before and all(after[k].name == v.name for k, v in before.items())
    assert any(v.name for v in before.values())
    for k, v in before.items():
        assert [(a.name, a.ordinal, a.alike) for a in after[k].alternatives] == [
            (a.name, a.ordinal, a.alike) for a in v.alternatives
        ]
