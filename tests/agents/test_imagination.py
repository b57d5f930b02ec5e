"""The Imagination Agent through the harness: separate context, re-rendered ghost, turn limit, scene untouched."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests.agents.openai_server import FakeOpenAI, completion, images_of, text_of
from waa.agents.imagination import ImaginationAgent
from waa.harness import Harness, HarnessConfig
from waa.models.config import ModelConfig
from waa.models.transcript import Transcript
from waa.world import make_world


class Script:
    """A test model: answers the listed calls in order, the last one forever."""

    def __init__(self, calls: list[tuple[str, dict]]) -> None:
        self.calls = calls
        self.n = 0

    def __call__(self, req: dict):
        name, args = self.calls[min(self.n, len(self.calls) - 1)]
        self.n += 1
        return completion(f"WHY: step {self.n}", [(name, json.dumps(args))], 500, 20)


@pytest.fixture(scope="module")
def world():
    w = make_world("robosuite/lift", 0)
    yield w
    w.close()


def harness_with(world, url: str) -> tuple[Harness, ImaginationAgent]:
    agent = ImaginationAgent(ModelConfig(model="imagine-test", base_url=url))
    h = Harness(world, HarnessConfig())
    h.enable_imagination(agent)
    _, fb = h.call("locate_point", {"query": "cube"})
    assert fb.ok, fb.message
    _, fb = h.call("preview_pose", {"point_id": fb.data["point_id"], "offset_xyz_m": [0.0, 0.0, 0.12]})
    assert fb.ok and fb.data["feasible"], fb.message
    return h, agent


def test_stops_after_six_turns_and_returns_only_a_failure(world):
    """A model that never finishes gets exactly 6 turns, one fresh Canvas each; nothing is registered or moved."""
    script = Script([("shift_preview", {"delta_xyz_m": [0.01, 0.0, 0.0], "frame": "base"})])
    with FakeOpenAI(script) as srv:
        h, agent = harness_with(world, srv.base_url)
        pending = h.references.pending_action()
        before_pos = np.array(pending.payload.position)
        qpos = world.data.qpos.copy()
        call, fb = h.call("imagine_action", {"instruction": "move it forward", "action_id": pending.id})
        h.close()
    assert not fb.ok and "did not finish within 6 turns" in fb.message
    assert len(srv.requests) == 6 and fb.data["imagination"]["turns"] == 6
    imgs = [images_of(r) for r in srv.requests]
    assert all(len(i) == 1 for i in imgs)  # only the latest Canvas per request
    assert not np.array_equal(imgs[0][0], imgs[-1][0])  # the ghost moved between renders
    assert "TURN 6/6" in text_of(srv.requests[-1]) and "at most 6 turns" in text_of(srv.requests[0])
    assert [t["function"]["name"] for t in srv.requests[0]["tools"]] == [
        "shift_preview",
        "rotate_preview",
        "finish_imagination",
    ]
    assert np.array_equal(world.data.qpos, qpos)  # the physical scene never changed
    assert np.allclose(pending.payload.position, before_pos)  # the original proposal is untouched
    assert h.references.pending_action().id == pending.id


def test_ready_returns_the_revised_proposal_as_a_new_action(world):
    """shift then finish('ready'): a new action id holds the shifted target; the main agent gets only that."""
    script = Script(
        [
            ("shift_preview", {"delta_xyz_m": [0.0, 0.02, 0.0], "frame": "base"}),
            ("rotate_preview", {"angle_deg": 5.0}),
            ("finish_imagination", {"status": "ready"}),
        ]
    )
    with FakeOpenAI(script) as srv:
        h, agent = harness_with(world, srv.base_url)
        pending = h.references.pending_action()
        qpos = world.data.qpos.copy()
        with Transcript().recording() as transcript:
            call, fb = h.call("imagine_action", {"instruction": "shift left 2 cm", "action_id": pending.id})
        h.close()
    assert fb.ok, fb.message
    new = h.references.get(fb.data["action_id"], "action")
    assert new.id != pending.id and h.references.pending_action().id == new.id
    assert np.allclose(new.payload.position - pending.payload.position, [0.0, 0.02, 0.0], atol=1e-9)
    assert len(srv.requests) == 3 and fb.data["imagination"]["status"] == "ready"
    assert "imagination_usage" not in fb.message and np.array_equal(world.data.qpos, qpos)
    usage = transcript.usage_by_role()["imagination"]
    assert len(transcript.calls) == 3 and usage["model_calls"] == 3 and usage["input_tokens"] == 1500
    # the main agent's next context shows only the result, none of the session's messages
    assert "WHY:" not in h.context_text() and new.id in h.context_text()
