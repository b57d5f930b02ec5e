"""Markdown files with a YAML front matter block, read with the line of every key.

A file starts with ``---``, the YAML block, ``---``, then Markdown. Lines reported here
are 1-based lines of the whole file, so a problem can name the exact line to edit.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from waa.skills.problems import Problem

#: Path of a value inside the front matter: keys and list indices, e.g. ("references", 0, "image").
KeyPath = tuple[str | int, ...]


@dataclass
class MarkedFile:
    """A parsed file.

    Attributes:
        path: The file.
        data: The front matter (``{}`` when missing or broken).
        lines: 1-based file line of every key path in ``data`` (``()`` is the block's first line).
        body: The Markdown after the front matter, as written.
        body_line: File line of the body's first line.
        problems: Why the front matter could not be read, if it could not.
    """

    path: Path
    data: dict[str, Any] = field(default_factory=dict)
    lines: dict[KeyPath, int] = field(default_factory=dict)
    body: str = ""
    body_line: int = 1
    problems: list[Problem] = field(default_factory=list)

    def line(self, *key: str | int) -> int:
        """Line of ``key`` (or of its nearest present parent, else the front matter's first line)."""
        k: KeyPath = tuple(key)
        while k and k not in self.lines:
            k = k[:-1]
        return self.lines.get(k, 1)


def _node_lines(node: yaml.Node, offset: int, prefix: KeyPath, out: dict[KeyPath, int]) -> None:
    out[prefix] = node.start_mark.line + offset
    if isinstance(node, yaml.MappingNode):
        for k, v in node.value:
            key = k.value if isinstance(k, yaml.ScalarNode) else str(k.value)
            out[(*prefix, key)] = k.start_mark.line + offset
            _node_lines(v, offset, (*prefix, key), out)
            out[(*prefix, key)] = k.start_mark.line + offset  # the key's line, not its value's
    elif isinstance(node, yaml.SequenceNode):
        for i, v in enumerate(node.value):
            _node_lines(v, offset, (*prefix, i), out)


def _read(path: Path) -> tuple[MarkedFile, str | None]:
    """A new record of ``path`` and its text (``None``, with the problem recorded, when unreadable)."""
    f = MarkedFile(path)
    try:
        return f, path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        f.problems.append(Problem(path, 0, f"cannot read the file: {e}"))
        return f, None


def read_marked(path: Path) -> MarkedFile:
    """Read ``path``; problems (unreadable, no front matter, bad YAML) go to ``problems``."""
    f, text = _read(path)
    if text is None:
        return f
    rows = text.split("\n")
    if not rows or rows[0].strip() != "---":
        f.problems.append(Problem(path, 1, "the file must start with a '---' line opening the YAML front matter"))
        f.body = text
        return f
    end = next((i for i in range(1, len(rows)) if rows[i].strip() == "---"), None)
    if end is None:
        f.problems.append(Problem(path, 1, "the front matter is not closed: add a '---' line after it"))
        return f
    f.body = "\n".join(rows[end + 1 :])
    f.body_line = end + 2
    _parse_block(f, "\n".join(rows[1:end]), 2)
    return f


def read_yaml(path: Path) -> MarkedFile:
    """A plain YAML file (a manifest) read the same way, lines counted from its first line."""
    f, text = _read(path)
    if text is not None:
        _parse_block(f, text, 1)
    return f


def _parse_block(f: MarkedFile, block: str, offset: int) -> None:
    try:
        node = yaml.compose(block, Loader=yaml.SafeLoader)
        data = yaml.safe_load(block)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        line = mark.line + offset if mark is not None else offset
        f.problems.append(Problem(f.path, line, f"not valid YAML: {getattr(e, 'problem', None) or e}"))
        return
    if not isinstance(data, dict):
        f.problems.append(Problem(f.path, offset, "expected a mapping of 'key: value' lines"))
        return
    f.data = data
    _node_lines(node, offset, (), f.lines)


def write_marked(path: Path, data: dict[str, Any], body: str) -> None:
    """Write a front matter block and a body (keys in the given order)."""
    block = yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=110).rstrip("\n")
    path.write_text(f"---\n{block}\n---\n{body.lstrip(chr(10))}", encoding="utf-8")
