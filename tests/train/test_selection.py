"""Turn selection: clean executions kept, refused / discarded / repeated dropped, recovery on request."""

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
    kept, dropped = select_turns(episode())
    assert [s.turn.turn for s in kept] == [1, 5, 6, 12]
    assert dropped == {"repeated_query": 1, "refused": 1, "discarded_preview": 1, "empty_grasp": 1, "recovery": 4}


def test_recovery_segment_kept_and_marked_on_request():
    """With recovery, the regrasp turns after the empty grasp are kept and marked; the empty grasp is not."""
    kept, _ = select_turns(episode(), recovery=True)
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
    kept, dropped = select_turns(turns, recovery=True)
    assert [(s.turn.turn, s.recovery) for s in kept] == [(2, "blocked_plan"), (3, None)]
    assert dropped == {"blocked_plan": 1}


def test_query_repeated_after_motion_is_kept():
    """The same query after the robot moved looks at a new scene: it is kept."""
    moved = turn(2, "close_gripper", "execution")
    moved.feedback["moved_robot"] = True
    turns = [
        turn(1, "detect_region", "query", {"query": "cube"}),
        moved,
        turn(3, "detect_region", "query", {"query": "cube"}),
    ]
    kept, dropped = select_turns(turns)
    assert [s.turn.turn for s in kept] == [1, 2, 3] and dropped == {}
