"""Inline skills (``skills.mode: inline``): the main agent receives a consulted skill itself.

The paper's alternative to the Skill Agent. ``consult_mmskill(skill_id, question?)`` makes no model
call: the skill's text goes under ACTIVE SKILL, as in agent mode, and up to ``max_reference_images``
of its reference images (in the skill's own order: state cards as listed, each card's images as
listed) are placed, labelled, before the Canvas of every main-agent turn until another skill is
consulted. Nothing of it describes the current scene, so nothing of it expires; the main agent
judges applicability from the latest Canvas itself. The consultation is recorded like one of the
Skill Agent (``consultation`` in the feedback's data, with ``mode: inline``), the skill note as the
turn's skill guidance, and the reference images in the main agent's recorded request.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from PIL import Image

from waa.agents.pilot import SkillImage
from waa.agents.skill_agent import Consultation
from waa.skills import Skill, SkillLibrary, SkillNotFound
from waa.tools import Feedback

if TYPE_CHECKING:
    from waa.harness.session import Harness


class InlineSkills:
    """Serves ``consult_mmskill`` without a Skill Agent (see the module docstring).

    Args:
        library: The validated skill library.
        max_reference_images: Most reference images of one skill the main agent is shown.
    """

    mode = "inline"

    def __init__(self, library: SkillLibrary, max_reference_images: int = 4) -> None:
        if max_reference_images < 0:
            raise ValueError(f"max_reference_images must be >= 0, got {max_reference_images}")
        self.library = library
        self.max_reference_images = max_reference_images
        self._images: dict[tuple[str, str], np.ndarray] = {}

    def describe(self) -> dict[str, Any]:
        return {
            "kind": "skill",
            "mode": self.mode,
            "library": self.library.info.to_record(),
            "max_reference_images": self.max_reference_images,
        }

    def catalogue(self) -> str:
        return self.library.catalogue()

    def close(self) -> None:
        self._images.clear()

    def chosen(self, skill: Skill) -> list[str]:
        """The reference ids the main agent is shown for ``skill``: the first ones within the budget."""
        return list(skill.references())[: self.max_reference_images]

    def consult(self, h: Harness, args: Any) -> Feedback:
        """Handler of ``consult_mmskill`` for harness ``h`` (bound by ``Harness.enable_skills``)."""
        try:
            skill = self.library.get(args.skill_id)
        except SkillNotFound as e:
            return Feedback.refused(f"consult_mmskill: {e}")
        ids = self.chosen(skill)
        refs = skill.references()
        c = Consultation(skill.name, args.question or "", mode=self.mode, status="ok")
        c.evidence = {
            "state_ids": list(dict.fromkeys(refs[r][0].id for r in ids)),
            "reference_ids": ids,
            "reason": f"inline: the skill's first {len(ids)} of {len(refs)} reference image(s) within the budget",
        }
        shown = ", ".join(ids) if ids else "none (the skill has no reference images)"
        note = (
            f"{skill.name} is loaded inline: its text is under ACTIVE SKILL; its reference images from past "
            f"episodes, not this scene, come before every Canvas until you consult another skill: {shown}."
        )
        h.control.set_inline_skill(skill.name, skill.text, note, ids)
        data = {"skill": skill.name, "version": skill.version, "library": self.library.info.to_record()}
        return Feedback(
            True,
            f"consult_mmskill({skill.name}): {note} The full skill text follows (also kept under ACTIVE SKILL).\n"
            f"{skill.text}",
            {**data, "consultation": c.to_record()},
        )

    def images(self, skill_id: str, reference_ids: list[str]) -> list[SkillImage]:
        """The labelled reference images ``reference_ids`` of skill ``skill_id`` (ids it no longer has are
        left out: a library is data, a restored session may name what is gone)."""
        try:
            skill = self.library.get(skill_id)
        except SkillNotFound:
            return []
        refs = skill.references()
        out = []
        for rid in reference_ids:
            if rid not in refs:
                continue
            card, r = refs[rid]
            key = (skill_id, rid)
            if key not in self._images:
                with Image.open(r.image) as im:
                    self._images[key] = np.asarray(im.convert("RGB"))
            label = (
                f"{r.id} (skill {skill.name}, state {card.id}: {card.holds} {r.polarity}, panel {r.panel}; "
                f"past episode): {r.caption}"
            )
            out.append(SkillImage(label, self._images[key]))
        return out
