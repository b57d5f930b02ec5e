"""Multimodal skills: the package format, libraries with version and content hash, validation,
capture of Canvas panels from traces into state cards, and the shipped seed skills."""

from waa.skills.errors import CaptureError, SkillError, SkillNotFound, SkillValidationError
from waa.skills.format import Reference, Skill, StateCard
from waa.skills.library import LibraryInfo, SkillLibrary, check_library, load_library, resolve, seed_path
from waa.skills.parse import load_skill
from waa.skills.problems import Problem
from waa.skills.recorded import reference_rgb

__all__ = [
    "CaptureError",
    "LibraryInfo",
    "Problem",
    "Reference",
    "Skill",
    "SkillError",
    "SkillLibrary",
    "SkillNotFound",
    "SkillValidationError",
    "StateCard",
    "check_library",
    "load_library",
    "load_skill",
    "reference_rgb",
    "resolve",
    "seed_path",
]
