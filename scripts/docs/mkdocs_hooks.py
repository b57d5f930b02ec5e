"""MkDocs hooks of the waa documentation (named in mkdocs.yml ``hooks:``).

* **Generated pages.** The tools reference, the command-line reference, the paper's conditions and the
  results pages are rendered from their sources on every build (the tool registries, the ``waa``
  parser, ``configs/paper/*.yaml``, ``results/*.json``) and added to the site in memory: they are never
  committed, so they cannot go stale. A file of the same name under ``docs/`` is refused.
* **Commands checked.** Every ``waa ...`` command in a page's code (blocks and inline spans) is parsed
  against the real parser: an unknown subcommand or flag is a warning, which ``mkdocs build --strict``
  (``make docs``, ``tests/test_docs.py``) turns into a failed build. ``make TARGET`` is checked against
  the Makefile the same way.
"""

from __future__ import annotations

import logging
import re
import sys
from pathlib import Path

from mkdocs.exceptions import PluginError
from mkdocs.structure.files import File, Files

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def _on_path() -> None:
    """This checkout's waa and the generators importable (MkDocs restores sys.path after loading a hook)."""
    for p in (str(HERE), str(ROOT)):  # ROOT first: this checkout's waa, not one the environment points at
        if p not in sys.path:
            sys.path.insert(0, p)


_on_path()

log = logging.getLogger("mkdocs.hooks.waa")

_flags: dict[tuple[str, ...], set[str]] | None = None
_make_targets: set[str] | None = None


def generated_pages() -> dict[str, str]:
    """Every generated page: path under docs/ -> Markdown."""
    _on_path()
    import cli_reference
    import paper_configs
    import results_pages
    import tools_reference

    pages = {
        tools_reference.PAGE: tools_reference.render(),
        cli_reference.PAGE: cli_reference.render(),
        paper_configs.PAGE: paper_configs.render(),
    }
    pages.update(results_pages.render())
    return pages


def on_files(files: Files, config) -> Files:
    try:
        pages = generated_pages()
    except Exception as e:  # a broken source (registry, config, results file) fails the build with its reason
        raise PluginError(f"waa docs: generating pages failed: {type(e).__name__}: {e}") from e
    for uri, text in pages.items():
        if files.get_file_from_path(uri) is not None:
            raise PluginError(f"waa docs: docs/{uri} is generated at build time; delete the committed copy")
        files.append(File.generated(config, uri, content=text))
    return files


# ---------------------------------------------------------------------------------------- commands


def command_flags() -> dict[tuple[str, ...], set[str]]:
    global _flags
    if _flags is None:
        _on_path()
        import cli_reference

        _flags = cli_reference.command_flags()
    return _flags


def make_targets() -> set[str]:
    global _make_targets
    if _make_targets is None:
        text = (ROOT / "Makefile").read_text(encoding="utf-8")
        _make_targets = set(re.findall(r"^([A-Za-z][\w-]*):", text, flags=re.M))
    return _make_targets


_FENCE = re.compile(r"^([ \t]*)(```+|~~~+)[^\n]*\n(.*?)^\1\2[ \t]*$", re.M | re.S)
# a code span: a run of backticks, then anything but a blank line, then a run of the same length
_INLINE = re.compile(r"(?<!`)(`+)(?!`)((?:(?!\n[ \t]*\n).)+?)(?<!`)\1(?!`)", re.S)
_STOP = {"|", "||", "&&", ";", ">", ">>", "2>", "&", "#", "->", "/", "=", "or", "then:"}


def _snippets(markdown: str) -> list[str]:
    """Command lines of a page: code block lines (continuations joined) and inline code spans."""
    out = []
    for m in _FENCE.finditer(markdown):
        out += re.sub(r"\\\n\s*", " ", m.group(3)).splitlines()
    rest = _FENCE.sub("", markdown)
    # indented code blocks: 4-space lines after a blank line (continuations joined)
    for m in re.finditer(r"(?:^[ \t]*\n)((?:^(?: {4}|\t).*\n?)+)", rest, flags=re.M):
        out += re.sub(r"\\\n\s*", " ", m.group(1)).splitlines()
    out += [" ".join(m.group(2).split()) for m in _INLINE.finditer(rest)]
    return out


def _clean(tok: str) -> str:
    return tok.strip("[](),;'\"")


def check_line(line: str) -> list[str]:
    """Problems of the ``waa`` / ``make`` commands on one line."""
    problems = []
    toks = line.split()
    flags = command_flags()
    for i, tok in enumerate(toks):
        start = None
        if tok in ("waa", ".venv/bin/waa") or tok.endswith("/bin/waa"):
            start = i + 1
        elif tok == "-m" and i + 1 < len(toks) and toks[i + 1] == "waa.cli":
            start = i + 2
        elif tok == "make" and i + 1 < len(toks):
            target = _clean(toks[i + 1])
            if re.fullmatch(r"[a-z][\w-]*", target) and target not in make_targets():
                problems.append(f"`make {target}`: no such Makefile target")
            continue
        if start is None:
            continue
        paths = [()]
        j = start
        # the subcommand chain: `skills list|validate` names several alternatives
        while j < len(toks):
            word = _clean(toks[j])
            subs = {p[len(paths[0])] for p in flags if len(p) == len(paths[0]) + 1 and p[: len(paths[0])] == paths[0]}
            if not subs or word.startswith("-") or not re.fullmatch(r"[a-z][a-z0-9|-]*", word):
                break
            alts = word.split("|")
            unknown = [a for a in alts if a not in subs]
            if unknown:
                shown = "waa " + " ".join((*paths[0], word))
                problems.append(f"`{shown}`: no such command {unknown[0]!r} (commands: {', '.join(sorted(subs))})")
                paths = []
                break
            paths = [(*paths[0], a) for a in alts]
            j += 1
            if len(alts) > 1:
                break
        if not paths or paths == [()]:
            continue
        known = set().union(*(flags[p] for p in paths))
        for tok2 in toks[j:]:
            if tok2 in _STOP or tok2.startswith("#"):
                break
            for part in _clean(tok2).split("|"):
                flag = part.split("=", 1)[0]
                if re.fullmatch(r"--?[a-zA-Z][\w-]*", flag) and flag not in known:
                    problems.append(f"`waa {' '.join(paths[0])}` has no flag {flag}")
    return problems


def on_page_markdown(markdown: str, page, config, files) -> str:
    seen = set()
    for line in _snippets(markdown):
        for problem in check_line(line):
            if problem not in seen:
                seen.add(problem)
                log.warning(f"{page.file.src_uri}: {problem}")
    return markdown


# ------------------------------------------------------------------------------- API docstrings

# The code's docstrings use Sphinx roles (":class:`X`", "~pkg.mod.X") and "::" before literal blocks;
# mkdocstrings renders them as Markdown, which leaves the markers standing. They are dropped here.
_ROLE = re.compile(r":(?:class|func|meth|mod|data|attr|exc|obj|const):(?=<code>)")
_TILDE = re.compile(r"<code>~(?:[\w]+\.)*([\w]+)</code>")
_LITERAL = re.compile(r"::</p>")


def on_page_content(html: str, page, config, files) -> str:
    if "doc doc-" not in html and "doc-contents" not in html:
        return html
    html = _ROLE.sub("", html)
    html = _TILDE.sub(r"<code>\1</code>", html)
    return _LITERAL.sub(":</p>", html)
