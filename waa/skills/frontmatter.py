"""Markdown files with a YAML front matter block, read with the line of every key.

A file starts with ``---``, the YAML block, ``---``, then Markdown. Lines reported here
are 1-based lines of the whole file, so a problem can name the exact line to edit.

Files are read through a :class:`~waa.traces.recorded.RecordedFolder` (inside it, bounded) and the
YAML is plain data: tags, anchors and aliases are refused before it is parsed (``yaml.safe_load``
alone would refuse ``!!python/...`` tags too, but as a parse problem among others, not as a refusal).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from waa.skills.problems import Problem
from waa.skills.recorded import finite_in
from waa.traces.errors import RecordedDataError
from waa.traces.recorded import RecordedFolder

#: Deepest nesting of mappings and lists a front matter may have (a skill card needs 4).
MAX_DEPTH = 16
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


def _read(folder: RecordedFolder, rel: str) -> tuple[MarkedFile, str]:
    """A new record of ``rel`` inside ``folder`` and its text (bounded, UTF-8, inside the folder)."""
    return MarkedFile(Path(folder.name(rel))), folder.read_text(rel, "skill file")


def read_marked(folder: RecordedFolder, rel: str) -> MarkedFile:
    """Read ``rel`` of ``folder``; problems (no front matter, bad YAML) go to ``problems``.

    Raises:
        RecordedDataError: If the file leaves the folder, is over the size limit or not UTF-8, or its front
            matter holds a YAML tag, an anchor or alias, or a number that is not finite.
    """
    f, text = _read(folder, rel)
    rows = text.split("\n")
    if not rows or rows[0].strip() != "---":
        f.problems.append(Problem(f.path, 1, "the file must start with a '---' line opening the YAML front matter"))
        f.body = text
        return f
    end = next((i for i in range(1, len(rows)) if rows[i].strip() == "---"), None)
    if end is None:
        f.problems.append(Problem(f.path, 1, "the front matter is not closed: add a '---' line after it"))
        return f
    f.body = "\n".join(rows[end + 1 :])
    f.body_line = end + 2
    _parse_block(f, "\n".join(rows[1:end]), 2)
    return f


def read_yaml(folder: RecordedFolder, rel: str) -> MarkedFile:
    """A plain YAML file (a manifest) of ``folder`` read the same way, lines counted from its first line."""
    f, text = _read(folder, rel)
    _parse_block(f, text, 1)
    return f


def _refuse_unsafe(f: MarkedFile, block: str, offset: int) -> None:
    """Refuse what plain data never needs: tags (``!!python/...`` names code), anchors and aliases (an alias
    bomb expands exponentially), nesting deeper than :data:`MAX_DEPTH` (the composer recurses)."""
    depth = 0
    for event in yaml.parse(block, Loader=yaml.SafeLoader):
        line = event.start_mark.line + offset
        tag = getattr(event, "tag", None)
        if tag is not None:
            shown = tag.replace("tag:yaml.org,2002:", "!!")
            raise RecordedDataError(f"{f.path}:{line}: YAML tag {shown!r} is refused: front matter is plain data")
        if isinstance(event, yaml.AliasEvent) or getattr(event, "anchor", None) is not None:
            raise RecordedDataError(f"{f.path}:{line}: YAML anchors and aliases are refused in front matter")
        if isinstance(event, yaml.CollectionStartEvent):
            depth += 1
            if depth > MAX_DEPTH:
                raise RecordedDataError(f"{f.path}:{line}: front matter nested more than {MAX_DEPTH} deep; refused")
        elif isinstance(event, yaml.CollectionEndEvent):
            depth -= 1


def _parse_block(f: MarkedFile, block: str, offset: int) -> None:
    try:
        _refuse_unsafe(f, block, offset)
        node = yaml.compose(block, Loader=yaml.SafeLoader)
        data = yaml.safe_load(block)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        line = mark.line + offset if mark is not None else offset
        why = " ".join(str(getattr(e, "problem", None) or e).split())
        f.problems.append(Problem(f.path, line, f"not valid YAML: {why}"))
        return
    if not isinstance(data, dict):
        f.problems.append(Problem(f.path, offset, "expected a mapping of 'key: value' lines"))
        return
    f.data = finite_in(data, f"{f.path}: front matter")
    _node_lines(node, offset, (), f.lines)


def write_marked(path: Path, data: dict[str, Any], body: str) -> None:
    """Write a front matter block and a body (keys in the given order)."""
    block = yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=110).rstrip("\n")
    path.write_text(f"---\n{block}\n---\n{body.lstrip(chr(10))}", encoding="utf-8")
