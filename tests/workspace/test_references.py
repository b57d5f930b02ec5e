"""The references registry: ids per kind, refusals with reasons, expiry by epoch."""

import pytest

from waa.workspace.references import ReferenceRefused, References, ReferencesConfig


def test_ids_are_distinct_across_kinds():
    """Ids carry their kind and a number unique across kinds."""
    refs = References()
    ids = [refs.add(k, None).id for k in ("region", "point", "seed", "action")]
    assert ids == ["region_1", "point_2", "seed_3", "action_4"]


def test_wrong_kind_is_refused_with_conversion_hint():
    """A grasp seed given to execute_action is refused and the pilot is told to use preview_grasp."""
    refs = References()
    seed = refs.add("seed", None)
    with pytest.raises(ReferenceRefused, match=r"seed_1 is a grasp seed, but execute_action needs an action id") as e:
        refs.get(seed.id, "action", "execute_action")
    assert str(e.value) == (
        "seed_1 is a grasp seed, but execute_action needs an action id; "
        "turn it into an action with preview_grasp(seed_id=...) first."
    )


def test_unknown_and_malformed_ids_list_valid_ones():
    """Unknown or malformed ids are refused and the valid ids of that kind are listed."""
    refs = References()
    refs.add("region", None, "bowl")
    assert (
        refs.refusal("region_7", "region", "propose_grasps") == "region_7 does not exist. Valid region ids: region_1."
    )
    msg = refs.refusal("the bowl", "region", "propose_grasps")
    assert msg.startswith("'the bowl' is not a reference id; propose_grasps needs a region id")
    assert "There is no valid" not in msg
    assert "There is no valid action now; make one with preview_pose" in refs.refusal("x", "action", "execute_action")


def test_action_expires_when_robot_moves_but_region_stays():
    """By default an action expires at the next physical operation; regions and points stay valid."""
    refs = References()
    region = refs.add("region", None)
    action = refs.add("action", {"plan": []})
    assert refs.refusal(action.id, "action", "execute_action") is None
    refs.advance()
    msg = refs.refusal(action.id, "action", "execute_action")
    assert "action_2 has expired: it was made before the robot moved (made at operation 0, now 1)" in msg
    assert refs.refusal(region.id, "region", "propose_grasps") is None
    assert refs.pending_action() is None


def test_configured_lifetimes():
    """max_age sets per-kind lifetimes (here: regions expire after two operations)."""
    refs = References(ReferencesConfig(max_age={"region": 1, "action": None}))
    region, action = refs.add("region", None), refs.add("action", None)
    refs.advance()
    assert refs.refusal(region.id, "region", "t") is None
    refs.advance()
    assert "has expired" in refs.refusal(region.id, "region", "t")
    assert refs.refusal(action.id, "action", "t") is None


def test_new_action_supersedes_pending_one():
    """Only the newest proposal is pending; the older one is refused as replaced."""
    refs = References()
    a1 = refs.add("action", None)
    a2 = refs.add("action", None)
    assert refs.pending_action() is a2
    assert refs.refusal(a1.id, "action", "execute_action") == (
        "action_1 was replaced by action_2 (only the latest proposal is pending). Valid action ids: action_2."
    )


def test_discard_and_execute_consume_actions():
    """Discarded and executed actions can no longer be used."""
    refs = References(ReferencesConfig(single_pending_action=False))
    a1, a2 = refs.add("action", None), refs.add("action", None)
    refs.discard(a1.id)
    refs.mark_executed(a2.id)
    assert "was discarded" in refs.refusal(a1.id, "action", "execute_action")
    assert "was already executed" in refs.refusal(a2.id, "action", "execute_action")
    with pytest.raises(ReferenceRefused, match=r"action_1 was discarded"):
        refs.discard(a1.id)


def test_snapshot_has_no_payloads():
    """The snapshot is JSON-able and holds labels, not payloads."""
    refs = References()
    refs.add("region", payload=object(), label="bowl", turn=3)
    snap = refs.snapshot()
    assert snap["references"] == [
        {
            "id": "region_1",
            "kind": "region",
            "label": "bowl",
            "epoch": 0,
            "parent": None,
            "turn": 3,
            "status": "valid",
            "status_note": "",
        }
    ]


def test_config_rejects_unknown_kind():
    """A lifetime for an unknown kind is a configuration error."""
    with pytest.raises(ValueError, match="unknown kinds"):
        ReferencesConfig(max_age={"grasp": 1})
