"""The command line of the page generators: print the rendered page, or write it with ``--out``."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path


def page_main(render: Callable[[], str], doc: str, argv: list[str] | None = None) -> int:
    """Parse ``--out``, render the page and print or write it; ``doc``'s first line is the ``--help`` text."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--out", type=Path, help="write the page here (default: print it)")
    a = ap.parse_args(argv)
    page = render()
    if a.out:
        a.out.write_text(page, encoding="utf-8")
    else:
        sys.stdout.write(page)
    return 0
