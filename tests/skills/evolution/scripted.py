"""Scripted Learner / Editor / Reviewer replies served by the local OpenAI-compatible test server."""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

from tests.agents.openai_server import FakeOpenAI, completion
from waa.models.client import ChatBackend
from waa.models.config import ModelConfig
from waa.skills.library import builtin_path

ROLES = {"You are the Learner": "learner", "You are the Editor": "editor", "You are the Reviewer": "reviewer"}


def role_of(request: dict[str, Any]) -> str:
    system = request["messages"][0]["content"]
    return next(r for k, r in ROLES.items() if system.startswith(k))


class Script:
    """Per-role queues of replies (a str is sent as is, anything else as JSON); records requests by role."""

    def __init__(self, **replies: list[Any]) -> None:
        self.queues = {k: list(v) for k, v in replies.items()}
        self.requests: dict[str, list[dict[str, Any]]] = {"learner": [], "editor": [], "reviewer": []}

    def __call__(self, request: dict[str, Any]):
        role = role_of(request)
        self.requests[role].append(request)
        reply = self.queues[role].pop(0)
        return completion(reply if isinstance(reply, str) else json.dumps(reply))


def backends(server: FakeOpenAI) -> dict[str, ChatBackend]:
    """Learner, Editor and Reviewer backends on the test server (reviewer under another model name)."""
    cfg = ModelConfig(model="test-learner", base_url=server.base_url, max_retries=0)
    rcfg = ModelConfig(model="test-reviewer", base_url=server.base_url, max_retries=0)
    return {
        "learner": ChatBackend(cfg, role="learner"),
        "editor": ChatBackend(cfg, role="editor"),
        "reviewer": ChatBackend(rcfg, role="reviewer"),
    }


def library_copy(tmp: Path) -> Path:
    """A writable copy of the expert library (its skills carry state cards for the roles to edit)."""
    dst = tmp / "library"
    shutil.copytree(builtin_path("expert"), dst)
    return dst


def candidate(frames: list[int], **over: Any) -> dict[str, Any]:
    c = {
        "id": "c1",
        "kind": "procedure",
        "title": "release a stacked cube only once it rests on the base",
        "applies_when": "a held cube is lowered over another cube",
        "relations": ["the held cube's bottom face touches the base cube's top face before the fingers open"],
        "guidance": {
            "approach": "Carry the cube above the base and lower it in short vertical drags.",
            "verify": "After opening, the cube stays centred on the base in both Contact views.",
        },
        "outcome_checks": ["the top cube sits flat on the base after the gripper opens"],
        "source_frames": frames,
    }
    c.update(over)
    return c


def proposal(
    frames: list[int],
    skill: str = "release_on_stack",
    checks: list[str] | None = None,
    panel: str | None = None,
    **over,
):
    p = {
        "operation": "add",
        "skill": skill,
        "rationale": "No skill says when a stacked object may be released; the demonstration shows it.",
        "evidence_frames": frames,
        "description": "Release a held object on top of another only once it rests squarely on it.",
        "when_to_use": "A held object is above the object it must be stacked on.",
        "sections": {
            "Approach": "Carry the held object above the base and lower it with short vertical drags.",
            "Align": "Centre the held object over the base in both Contact views before the last drag down.",
            "Verify": "Open the gripper only when the held object touches the base; afterwards it must stay on it.",
            "Recover": "If it tilts or slides off, grasp it again, lift it 2-4 cm and repeat the alignment.",
        },
        "states": [
            {
                "id": "resting_on_base",
                "holds": "The held object touches the base's top face, centred in both views.",
                "checks": checks or ["no gap is visible between the two objects in the Contact views"],
                "references": [
                    {"frame": frames[-1], "polarity": "positive", "caption": "just before release", "panel": panel}
                ],
            }
        ],
        "applicability_change": "",
    }
    p.update(over)
    return p


ACCEPT = {"verdict": "accept", "issues": []}


def revise(issue: str) -> dict[str, Any]:
    return {"verdict": "revise", "issues": [issue]}


Responder = Callable[[dict[str, Any]], Any]
