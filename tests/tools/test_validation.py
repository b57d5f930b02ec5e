"""Argument validation of every tool: the specific, actionable message for each kind of mistake."""

import pytest

from waa.tools import ToolArgumentError, imagination_registry, main_registry, skill_registry

MAIN = main_registry()
IMAG = imagination_registry()
SKILL = skill_registry()


def _error(registry, tool, args):
    """The message of the refusal of ``tool(args)``: addressed by the tool's name."""
    with pytest.raises(ToolArgumentError, match=rf"^{tool}: ") as e:
        registry[tool].validate(args)
    return str(e.value)


@pytest.mark.parametrize(
    ("tool", "args", "expected"),
    [
        ("detect_region", {}, "'query' is required (string)"),
        ("detect_region", {"query": 3}, "'query' must be a string, got a number 3"),
        ("detect_region", {"query": "   "}, "'query' must not be empty"),
        ("propose_grasps", {"region_id": ["region_1"]}, "'region_id' must be a string, got an array of 1"),
        ("locate_point", {"query": "plate", "force_refresh": "yes"}, "'force_refresh' must be a boolean"),
        ("preview_pose", {"point_id": "point_1", "offset_xyz_m": [0, 0]}, "must be an array of 3 numbers"),
        (
            "preview_pose",
            {"point_id": "point_1", "offset_xyz_m": [0, 0, 2.0]},
            "'offset_xyz_m[2]' must be between",
        ),
        (
            "preview_pose",
            {"point_id": "point_1", "offset_xyz_m": [0, "a", 0]},
            "'offset_xyz_m[1]' must be a number",
        ),
        (
            "preview_pose",
            {"point_id": "point_1", "offset_xyz_m": [0, 0, 0], "quaternion_xyzw": [0, 0, 0, 0.2]},
            "'quaternion_xyzw' must be a unit quaternion [x, y, z, w], got norm 0.2",
        ),
        ("preview_grasp", {"seed": "seed_3"}, "unknown argument 'seed' (did you mean 'seed_id'?)"),
        (
            "imagine_action",
            {"instruction": "x" * 501},
            "'instruction' must be at most 500 characters, got 501",
        ),
        (
            "move_tcp_delta",
            {"axis": "up", "end": [1, 2]},
            "'axis' must be one of horizontal, vertical, diagonal",
        ),
        ("move_tcp_delta", {"axis": "vertical", "end": [1, 2, 3]}, "'end' must be an array of 2 numbers"),
        ("move_tcp_delta", {"axis": "vertical", "end": [-4, 2]}, "'end[0]' must be at least 0, got -4"),
        ("rotate_tcp_delta", {"angle_deg": 15}, "'angle_deg' must be between -10 and 10, got 15"),
        ("rotate_tcp_delta", {"angle_deg": float("inf")}, "'angle_deg' must be a finite number, got inf"),
        ("rotate_tcp_delta", {"angle_deg": True}, "'angle_deg' must be a number, got a boolean true"),
        ("open_gripper", {"force": 1}, "unknown argument 'force'; the tool takes no arguments"),
        ("execute_action", {"action_id": None}, "'action_id' is required"),
        ("consult_mmskill", {"skill_id": "pick", "question": 5}, "'question' must be a string"),
        (
            "finish_task",
            {"success": "true"},
            "'success' must be a boolean (true or false), got a string 'true'",
        ),
        ("finish_task", {"success": 1}, "'success' must be a boolean (true or false), got a number 1"),
    ],
)
def test_main_tool_rejections(tool, args, expected):
    """Each main-agent mistake is refused with a message naming the argument and the allowed values."""
    assert expected in _error(MAIN, tool, args)


def test_message_carries_signature_and_every_problem():
    """One message lists all problems of a call and ends with the tool's signature."""
    msg = _error(MAIN, "preview_pose", {"offset_xyz_m": [0.1], "frame": "base"})
    assert "'point_id' is required" in msg
    assert "'offset_xyz_m' must be an array of 3 numbers, got an array of 1 [0.1]" in msg
    assert "unknown argument 'frame'" in msg
    assert msg.endswith(
        "Expected preview_pose(point_id: string, offset_xyz_m: number[3], quaternion_xyzw?: number[4])."
    )


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        ({"delta_xyz_m": [0.04, 0, 0], "frame": "base"}, "'delta_xyz_m[0]' must be between -0.03 and 0.03"),
        ({"delta_xyz_m": [0, 0, -0.05], "frame": "base"}, "'delta_xyz_m[2]' must be between -0.03 and 0.08"),
        ({"delta_xyz_m": [0, 0, 0.09], "frame": "base"}, "'delta_xyz_m[2]' must be between -0.03 and 0.08"),
        (
            {"delta_xyz_m": [0, 0, 0.05], "frame": "tool"},
            "between -0.03 and 0.03 in the tool frame, got 0.05",
        ),
        ({"delta_xyz_m": [0, 0, 0], "frame": "world"}, "'frame' must be one of base, tool"),
    ],
)
def test_shift_preview_bounds(args, expected):
    """shift_preview allows 3 cm per component, 8 cm only along +z of the base frame."""
    assert expected in _error(IMAG, "shift_preview", args)


def test_shift_preview_accepts_large_base_lift():
    """An 8 cm lift in the base frame is within bounds."""
    args = IMAG["shift_preview"].validate({"delta_xyz_m": [0.03, -0.03, 0.08], "frame": "base"})
    assert args.delta_xyz_m == [0.03, -0.03, 0.08]


def test_imagination_status_enum():
    """finish_imagination takes only ready or failed."""
    assert "'status' must be one of ready, failed, got a string 'done'" in _error(
        IMAG, "finish_imagination", {"status": "done"}
    )


@pytest.mark.parametrize(
    ("tool", "args", "expected"),
    [
        (
            "select_skill_evidence",
            {"state_ids": ["a", "b", "c"], "reference_ids": [], "reason": "r"},
            "'state_ids' may hold at most 2 items, got 3",
        ),
        (
            "select_skill_evidence",
            {"state_ids": [], "reference_ids": ["r1"] * 5, "reason": "r"},
            "'reference_ids' may hold at most 4 items, got 5",
        ),
        (
            "select_skill_evidence",
            {"state_ids": [], "reference_ids": [], "reason": "x" * 241},
            "'reason' must be at most 240 characters, got 241",
        ),
        (
            "report_skill_guidance",
            {"applicability": "yes", "reference_differences": [], "uncertainty": []},
            "'applicability' must be one of applicable, not_applicable, uncertain",
        ),
        (
            "report_skill_guidance",
            {"applicability": "uncertain", "reference_differences": ["d" * 121], "uncertainty": []},
            "'reference_differences[0]' must be at most 120 characters, got 121",
        ),
        (
            "report_skill_guidance",
            {"applicability": "uncertain", "reference_differences": [], "uncertainty": ["a", 2]},
            "'uncertainty[1]' must be a string, got a number 2",
        ),
    ],
)
def test_skill_tool_rejections(tool, args, expected):
    """The Skill Agent's limits (2 states, 240-char reason, 2 statements of 120 chars) are enforced."""
    assert expected in _error(SKILL, tool, args)


def test_validated_values_are_normalised():
    """Integers in number arrays become floats and the record keeps declaration order without omitted args."""
    d = MAIN["preview_pose"]
    args = d.validate({"offset_xyz_m": [0, 0, 0], "point_id": "point_2", "quaternion_xyzw": None})
    assert args.offset_xyz_m == [0.0, 0.0, 0.0] and all(isinstance(x, float) for x in args.offset_xyz_m)
    assert list(d.record(args)) == ["point_id", "offset_xyz_m"]
