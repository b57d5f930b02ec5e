"""Decoding model tool calls: JSON objects only, never code."""

import pytest

from waa.tools import ToolCallParseError, parse_arguments, parse_tool_call


def test_json_text_and_mapping_decode():
    """A JSON text and an already-decoded mapping give the same arguments."""
    assert parse_arguments('{"action_id": "action_4"}') == {"action_id": "action_4"}
    assert parse_arguments({"action_id": "action_4"}) == {"action_id": "action_4"}
    assert parse_arguments("") == {} and parse_arguments(None) == {}


@pytest.mark.parametrize(
    ("raw", "expected"),
    [
        ("{'action_id': 'action_4'}", "not valid JSON"),
        ("__import__('os').system('true')", "not valid JSON"),
        ('["action_4"]', "must be a JSON object of named arguments, got list"),
        ('{"angle_deg": NaN}', "non-finite number NaN"),
        ('{"angle_deg": -Infinity}', "non-finite number -Infinity"),
    ],
)
def test_non_json_is_refused(raw, expected):
    """Python literals, code, arrays and NaN tokens are refused with the cause."""
    with pytest.raises(ToolCallParseError, match=expected):
        parse_arguments(raw)


def test_openai_call_shape():
    """Both the nested and the flat OpenAI call shapes decode."""
    nested = {"id": "c1", "type": "function", "function": {"name": "open_gripper", "arguments": "{}"}}
    assert parse_tool_call(nested) == ("open_gripper", {})
    assert parse_tool_call({"name": " finish_task ", "arguments": '{"success": true}'}) == (
        "finish_task",
        {"success": True},
    )
    with pytest.raises(ToolCallParseError, match="no function name"):
        parse_tool_call({"function": {"arguments": "{}"}})
