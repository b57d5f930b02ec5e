"""The Skill Agent's reporting functions (paper appendix E, third table): no robot access at all."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from waa.tools.definition import ToolClass, ToolDefinition
from waa.tools.fields import arg
from waa.tools.limits import (
    MAX_SKILL_REASON_CHARS,
    MAX_SKILL_STATEMENT_CHARS,
    MAX_SKILL_STATEMENTS,
    MAX_SKILL_STATES,
)


@dataclass(frozen=True)
class SelectSkillEvidenceArgs:
    state_ids: list[str] = arg("Skill states relevant to the question.", max_items=MAX_SKILL_STATES)
    reference_ids: list[str] = arg("Reference images to look at next; empty if the text suffices.")
    reason: str = arg("Why this evidence.", max_chars=MAX_SKILL_REASON_CHARS)


@dataclass(frozen=True)
class ReportSkillGuidanceArgs:
    applicability: Literal["applicable", "not_applicable", "uncertain"] = arg(
        "Whether the skill fits the current scene."
    )
    reference_differences: list[str] = arg(
        "Differences between the references and the current scene that matter.",
        max_items=MAX_SKILL_STATEMENTS,
        max_chars=MAX_SKILL_STATEMENT_CHARS,
    )
    uncertainty: list[str] = arg(
        "Relations that cannot be confirmed from the current views.",
        max_items=MAX_SKILL_STATEMENTS,
        max_chars=MAX_SKILL_STATEMENT_CHARS,
    )


def skill_definitions(max_reference_images: int) -> list[ToolDefinition]:
    """Definitions of the Skill Agent's functions.

    Args:
        max_reference_images: Largest number of reference images one selection may ask for.
    """
    q = ToolClass.QUERY
    return [
        ToolDefinition(
            "select_skill_evidence",
            q,
            "Choose the few skill states and reference images needed to answer the consultation.",
            SelectSkillEvidenceArgs,
            {"state_ids": ["grasped"], "reference_ids": ["grasped_side"], "reason": "check finger depth"},
            terminal=True,
            arg_overrides={"reference_ids": {"max_items": max_reference_images}},
        ),
        ToolDefinition(
            "report_skill_guidance",
            q,
            "Report whether the skill applies here, the scene differences that matter and what stays "
            "uncertain. Empty lists when there is nothing to add.",
            ReportSkillGuidanceArgs,
            {"applicability": "applicable", "reference_differences": [], "uncertainty": ["rim occluded"]},
            terminal=True,
        ),
    ]
