"""Markdown table cells for the generated pages (Python-Markdown's ``tables`` extension)."""

from __future__ import annotations

import re

_CODE = re.compile(r"(`+)(.+?)\1")


def cell(text: object) -> str:
    """One table cell: on one line, pipes escaped outside code spans (inside one a pipe is literal)."""
    if text is None:
        return ""
    s = " ".join(str(text).split())
    out, pos = [], 0
    for m in _CODE.finditer(s):
        out.append(s[pos : m.start()].replace("|", "\\|"))
        out.append(m.group(0))
        pos = m.end()
    out.append(s[pos:].replace("|", "\\|"))
    return "".join(out)


def table(header: list[str], rows: list[list]) -> list[str]:
    """A Markdown table (and the blank line after it)."""
    return [
        "| " + " | ".join(header) + " |",
        "|" + "---|" * len(header),
        *("| " + " | ".join(cell(c) for c in r) + " |" for r in rows),
        "",
    ]
