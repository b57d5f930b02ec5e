"""Turn selection: clean executions kept, refused / discarded / repeated dropped, recovery segments found and
kept only when accepted."""

from waa.traces.records import TurnRecord
from waa.train.selection import select_turns


def turn(n, name, cls, args=None, ok=True, data=None, error=None):
    call = {"name": name, "arguments": args or {}, "class": cls, "error": error}
    return TurnRecord(n, 0.0, "p", call, {"ok": ok, "data": data or {}})


def episode():
    return [
        turn(1, "detect_region", "query", {"query": "cube"}, data={"region_id": "region_1"}),
        turn(2, "detect_region", "query", {"query": "cube"}, data={"region_id": "region_2"}),
        turn(3, "bogus", "query", ok=False, error="unknown function"),
        turn(4, "preview_grasp", "proposal", {"seed_id": "seed_1"}, data={"action_id": "action_1", "feasible": True}),
        turn(5, "preview_grasp", "proposal", {"seed_id": "seed_2"}, data={"action_id": "action_2", "feasible": True}),
        turn(6, "execute_action", "execution", {"action_id": "action_2"}, data={"reached": True}),
        turn(7, "close_gripper", "execution", data={"empty": True}),
        turn(8, "open_gripper", "execution"),
        turn(9, "preview_grasp", "proposal", {"seed_id": "seed_3"}, data={"action_id": "action_3", "feasible": True}),
        turn(10, "execute_action", "execution", {"action_id": "action_3"}, data={"reached": True}),
        turn(11, "close_gripper", "execution", data={"empty": False}),
        turn(12, "move_tcp_delta", "execution", {"axis": "vertical"}),
    ]


def test_clean_selection_drops_each_kind():
    """Repeated query, refused call, discarded preview, empty grasp and its recovery are dropped."""
    sel = select_turns(episode())
    assert [s.turn.turn for s in sel.kept] == [1, 5, 6, 12]
    assert sel.dropped == {"repeated_query": 1, "refused": 1, "discarded_preview": 1, "empty_grasp": 1, "recovery": 4}
    assert sel.reasons[7] == "empty_grasp" and sel.reasons[9] == "recovery"


def test_segment_is_described_whether_or_not_it_is_accepted():
    """The empty grasp opens one resolved segment: its turns, its span and no further failure."""
    (seg,) = select_turns(episode()).segments
    assert (seg.kind, seg.opened_by.turn, seg.resolved, seg.failures) == ("empty_grasp", 7, True, 0)
    assert [t.turn for t in seg.turns] == [8, 9, 10, 11] and seg.span == [7, 8, 9, 10, 11]


def test_recovery_segment_kept_and_marked_when_accepted():
    """An accepted segment's regrasp turns are kept and marked; the empty grasp is not."""
    seen = []
    kept = select_turns(episode(), accept=lambda seg: seen.append(seg.kind) or True).kept
    assert seen == ["empty_grasp"]
    marks = {s.turn.turn: s.recovery for s in kept}
    assert marks == {
        1: None,
        5: None,
        6: None,
        8: "empty_grasp",
        9: "empty_grasp",
        10: "empty_grasp",
        11: "empty_grasp",
        12: None,
    }


def test_blocked_plan_segment():
    """An infeasible preview is dropped; the revision up to the next feasible plan is a recovery segment."""
    turns = [
        turn(1, "preview_grasp", "proposal", {"seed_id": "s1"}, data={"action_id": "action_1", "feasible": False}),
        turn(
            2,
            "adjust_proposal",
            "proposal",
            {"action_id": "action_1"},
            data={"action_id": "action_2", "feasible": True},
        ),
        turn(3, "execute_action", "execution", {"action_id": "action_2"}, data={"reached": True}),
    ]
    sel = select_turns(turns, accept=lambda seg: True)
    assert [(s.turn.turn, s.recovery) for s in sel.kept] == [(2, "blocked_plan"), (3, None)]
    assert sel.dropped == {"blocked_plan": 1}


def test_unresolved_segment_and_failures_inside():
    """A second empty grasp is a failure of the same segment; one never followed by a holding grasp is unresolved."""
    turns = [
        turn(1, "close_gripper", "execution", data={"empty": True}),
        turn(2, "open_gripper", "execution"),
        turn(3, "close_gripper", "execution", data={"empty": True}),
        turn(4, "open_gripper", "execution"),
    ]
    (seg,) = select_turns(turns).segments
    assert (seg.resolved, seg.failures, [t.turn for t in seg.turns]) == (False, 1, [2, 4])


def test_query_repeated_after_motion_is_kept():
    """The same query after the robot moved looks at a new scene: it is kept."""
    moved = turn(2, "close_gripper", "execution")
    moved.feedback["moved_robot"] = True
    turns = [
        turn(1, "detect_region", "query", {"query": "cube"}),
        moved,
        turn(3, "detect_region", "query", {"query": "cube"}),
    ]
    sel = select_turns(turns)
    assert [s.turn.turn for s in sel.kept] == [1, 2, 3] and sel.dropped == {}
