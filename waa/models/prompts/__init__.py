"""System prompts of the model-driven agents, kept as package data (``*.md`` beside this file).

A prompt may hold ``{field}`` placeholders; :func:`load_prompt` fills them and refuses a
missing field, so a prompt and its caller cannot drift apart silently.
"""

from __future__ import annotations

import string
from functools import cache
from importlib import resources

from waa.models.errors import PromptError


@cache
def prompt_text(name: str) -> str:
    """The raw text of prompt ``name`` (``main``, ``imagination``, ``grounding``)."""
    path = resources.files(__package__) / f"{name}.md"
    if not path.is_file():
        names = sorted(p.name[:-3] for p in resources.files(__package__).iterdir() if p.name.endswith(".md"))
        raise PromptError(f"no prompt {name!r}; prompts are: {', '.join(names)}")
    return path.read_text(encoding="utf-8").strip()


def load_prompt(name: str, **fields: str) -> str:
    """Prompt ``name`` with its ``{placeholders}`` filled from ``fields``."""
    text = prompt_text(name)
    needed = {f for _, f, _, _ in string.Formatter().parse(text) if f}
    missing = needed - set(fields)
    if missing:
        raise PromptError(f"prompt {name!r} needs {', '.join(sorted(missing))}")
    return text.format(**fields)
