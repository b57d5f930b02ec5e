"""Generated JSON schemas: valid JSON Schema, OpenAI tools format, consistent with the validator."""

import json

import jsonschema
import pytest

from waa.tools import MainToolsConfig, ToolArgumentError, imagination_registry, main_registry, skill_registry

ALL = [d for reg in (main_registry(), imagination_registry(), skill_registry()) for d in reg]
PAPER_NAMES = {
    "detect_region": ["query", "within_region_id"],
    "propose_grasps": ["region_id"],
    "locate_point": ["query", "within_region_id", "force_refresh"],
    "preview_pose": ["point_id", "offset_xyz_m", "quaternion_xyzw"],
    "preview_grasp": ["seed_id"],
    "imagine_action": ["instruction", "action_id"],
    "move_tcp_delta": ["axis", "end", "start"],
    "rotate_tcp_delta": ["angle_deg"],
    "open_gripper": [],
    "close_gripper": [],
    "discard_action": ["action_id"],
    "execute_action": ["action_id"],
    "consult_mmskill": ["skill_id", "question"],
    "finish_task": ["success"],
    "shift_preview": ["delta_xyz_m", "frame"],
    "rotate_preview": ["angle_deg"],
    "finish_imagination": ["status"],
    "select_skill_evidence": ["state_ids", "reference_ids", "reason"],
    "report_skill_guidance": ["applicability", "reference_differences", "uncertainty"],
}


def test_every_paper_function_is_defined_with_its_argument_names():
    """The three registries hold exactly the paper's functions with the paper's argument names."""
    assert {d.name: [s.name for s in d.specs] for d in ALL} == PAPER_NAMES


@pytest.mark.parametrize("definition", ALL, ids=lambda d: d.name)
def test_schema_is_valid_and_example_validates(definition):
    """Each schema is valid JSON Schema and its example passes both jsonschema and our validator."""
    entry = definition.openai_schema()
    json.dumps(entry)  # JSON-able
    assert entry["type"] == "function" and entry["function"]["name"] == definition.name
    params = entry["function"]["parameters"]
    jsonschema.Draft202012Validator.check_schema(params)
    jsonschema.validate(definition.example, params)
    definition.validate(definition.example)


@pytest.mark.parametrize("definition", ALL, ids=lambda d: d.name)
def test_schema_and_validator_agree_on_unknown_arguments(definition):
    """An extra argument is refused by the schema and by the validator alike."""
    bad = {**definition.example, "bogus": 1}
    with pytest.raises(jsonschema.ValidationError, match=r"Additional properties are not allowed \('bogus' was"):
        jsonschema.validate(bad, definition.parameters())
    with pytest.raises(ToolArgumentError, match=rf"^{definition.name}: unknown argument 'bogus'"):
        definition.validate(bad)


def test_schema_carries_bounds_and_enums():
    """Bounds and enums appear as schema keywords, not only in prose."""
    reg = main_registry()
    rot = reg["rotate_tcp_delta"].parameters()["properties"]["angle_deg"]
    assert (rot["minimum"], rot["maximum"]) == (-10.0, 10.0)
    move = reg["move_tcp_delta"].parameters()
    assert move["properties"]["axis"]["enum"] == ["horizontal", "vertical", "diagonal"]
    assert move["required"] == ["axis", "end"]
    assert move["properties"]["end"]["minItems"] == move["properties"]["end"]["maxItems"] == 2
    with pytest.raises(jsonschema.ValidationError, match="11 is greater than the maximum of 10"):
        jsonschema.validate({"angle_deg": 11}, reg["rotate_tcp_delta"].parameters())


def test_configured_bounds_reach_schema_and_validator():
    """A drag-coordinate bound from the config shows in the schema and is enforced."""
    reg = main_registry(MainToolsConfig(drag_coordinate_max=1000))
    d = reg["move_tcp_delta"]
    assert d.parameters()["properties"]["end"]["items"]["maximum"] == 1000
    with pytest.raises(ToolArgumentError, match=r"'end\[1\]' must be between 0 and 1000, got 1200"):
        d.validate({"axis": "vertical", "end": [10, 1200]})


def test_finish_task_removable_by_config():
    """finish_task is left out of the main registry when disabled."""
    assert "finish_task" in main_registry()
    reg = main_registry(MainToolsConfig(finish_task=False))
    assert "finish_task" not in reg and len(reg) == 13
    assert "finish_task" not in {t["function"]["name"] for t in reg.openai_tools()}


def test_tool_classes():
    """Only execution tools may move the robot; previews and queries never do."""
    reg = main_registry()
    movers = {d.name for d in reg if d.moves_robot}
    assert movers == {"move_tcp_delta", "rotate_tcp_delta", "open_gripper", "close_gripper", "execute_action"}
    assert {d.name for d in reg if d.tool_class.value == "proposal"} == {
        "preview_pose",
        "preview_grasp",
        "imagine_action",
        "discard_action",
    }
    assert all(not d.moves_robot for d in imagination_registry()) and all(not d.moves_robot for d in skill_registry())
