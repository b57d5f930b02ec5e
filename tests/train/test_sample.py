"""A recorded request as a sample input: no earlier-turn model text, an answer format matching the targets."""

import pytest

from waa.agents.main_prompt import CALL_ONLY_FORMAT, call_only, user_text
from waa.models.prompts import load_prompt
from waa.train.errors import ExportError
from waa.train.sample import Leak, reply_pieces, sample_input


def request(user: str, system: str = "You are the robot.\n\nANSWER FORMAT\nTwo lines.\nOBSERVED: x\nINTENT: y"):
    return [
        {"role": "system", "content": system},
        {"role": "user", "content": [{"type": "text", "text": user}, {"type": "image"}]},
    ]


class View:
    """The fields of a PilotView that :func:`user_text` reads."""

    instruction = "lift the red cube"
    context = "CONTROL MEMORY (commanded, not verified):\n  (none yet)"


def test_the_pilots_own_wording_is_changed_to_ask_for_the_call_alone():
    """The main prompt's ANSWER FORMAT block, the user text's closing request and the format note of the real
    `openai` pilot wording all ask for the call alone once rewritten; the previous INTENT line is gone."""
    system = load_prompt("main", profile_name="p", coordinate_text="c", skills_section="")
    note = "your previous reply contained no function call, so nothing was done. Write OBSERVED / INTENT, then call "
    note += "exactly one of the listed functions."
    user = user_text(View(), note=note, last_intent="grasp the cube from the left side now")
    sample = sample_input(request(user, system), ["INTENT: grasp the cube from the left side now"], False, "ex")
    system_out, user_out = sample.messages[0]["content"], sample.messages[1]["content"][0]["text"]
    for text in (system_out, user_out):
        assert "OBSERVED" not in text and "INTENT" not in text
    assert CALL_ONLY_FORMAT in system_out and user_out.endswith("Reply with exactly one function call.")
    assert "Call exactly one of the listed functions." in user_out
    assert sample.removed_lines == ["YOUR PREVIOUS INTENT: grasp the cube from the left side now"] and sample.reworded
    assert sample.messages[1]["content"][1] == {"type": "image"}


def test_keep_reasoning_keeps_the_wording_but_not_earlier_text():
    """With the teacher's lines kept in the targets the prompt still asks for them; earlier INTENT still goes."""
    user = user_text(View(), last_intent="grasp the cube from the left side now")
    sample = sample_input(request(user), [], True, "ex")
    text = sample.messages[1]["content"][0]["text"]
    assert "Reply with OBSERVED / INTENT" in text and "YOUR PREVIOUS INTENT" not in text and not sample.reworded
    assert sample.messages[0]["content"].endswith("INTENT: y")


def test_history_before_the_turns_request_is_left_out():
    """Earlier user / assistant messages of a pilot with history are dropped; the system and last user stay."""
    messages = request("TASK: x\nReply with exactly one function call.")
    history = [
        {"role": "user", "content": "TASK: x (turn 1)"},
        {"role": "assistant", "content": "OBSERVED: old\nINTENT: old"},
    ]
    sample = sample_input([messages[0], *history, messages[1]], [], False, "ex")
    assert [m["role"] for m in sample.messages] == ["system", "user"] and sample.dropped_messages == 2


def test_earlier_reply_text_elsewhere_is_a_leak_unless_it_repeats_the_task():
    """A long piece of an earlier reply anywhere in the input is a leak; one that is the task's own words is not."""
    reply = "OBSERVED: the cube sits left of the gripper in Contact Front\nINTENT: close on the cube"
    assert reply_pieces(reply) == ["the cube sits left of the gripper in Contact Front"]
    leaked = request("TASK: x\nNOTE: the cube sits left of the gripper in Contact Front\nReply with exactly one")
    with pytest.raises(Leak, match="earlier turn's reply text"):
        sample_input(leaked, [reply], False, "ex")
    task = "put the bowl on the plate and the mug on the shelf"
    same = request(f"TASK: {task}\nReply with exactly one function call.")
    sample_input(same, [f"INTENT: {task}"], False, "ex", instruction=task)


def test_unknown_wording_asking_for_reasoning_is_refused():
    """A prompt asking for OBSERVED / INTENT in words the export does not know is refused with where it is."""
    with pytest.raises(ExportError, match=r"ex: the prompt asks for INTENT .*--keep-reasoning"):
        sample_input(request("State your INTENT first, then call."), [], False, "ex")
    with pytest.raises(ExportError, match="no user message"):
        sample_input([{"role": "system", "content": "s"}], [], False, "ex")


def test_the_served_call_only_prompt_is_the_training_prompt():
    """A recorded reasoned request, as a sample, has exactly the text the `openai` pilot sends with
    answer_format=call for the same view, note and previous intent: the student is served what it learned."""
    from waa.agents.main_prompt import system_prompt

    class PilotLike(View):
        profile = type("P", (), {"name": "pixel_xy"})()
        coordinate_text, skills, skill_mode = "c", "", "agent"

    note = "your previous reply contained no function call, so nothing was done. Write OBSERVED / INTENT, then call "
    note += "exactly one of the listed functions."
    view = PilotLike()
    recorded = request(user_text(view, note, "grasp the cube from the left side now"), system_prompt(view))
    sample = sample_input(recorded, ["INTENT: grasp the cube from the left side now"], False, "ex")
    served_user = user_text(
        view, note=call_only(note), last_intent="grasp the cube from the left side now", answer="call"
    )
    assert sample.messages[0]["content"] == system_prompt(view, "call")
    assert sample.messages[1]["content"][0]["text"] == served_user
