"""The documentation site builds strictly, offline, with its generated pages (what `make docs` does).

``mkdocs build --strict`` fails on any warning: a broken link or anchor, a page missing from the
navigation, a `waa` command or flag in a page that the parser does not have (scripts/docs/mkdocs_hooks.py),
an included file that does not exist, a results file without provenance, a committed copy of a
generated page.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS_SCRIPTS = ROOT / "scripts" / "docs"
sys.path.insert(0, str(DOCS_SCRIPTS))

import cli_reference  # noqa: E402
import mkdocs_hooks as hooks  # noqa: E402
import results_pages  # noqa: E402
import tools_reference  # noqa: E402

GENERATED = [
    "reference/tools/index.html",
    "reference/cli/index.html",
    "reproducing/configs/index.html",
    "results/index.html",
    "results/scripted-expert/index.html",
    "results/speed-and-costs/index.html",
]


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("site")
    env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}
    proc = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--quiet", "-d", str(out)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, f"mkdocs build --strict failed:\n{proc.stdout}\n{proc.stderr}"
    return out


def test_site_builds_strictly_with_the_generated_pages(site):
    for page in GENERATED:
        assert (site / page).is_file(), page
    assert (site / "search" / "search_index.json").is_file()
    tools = (site / "reference/tools/index.html").read_text(encoding="utf-8")
    assert "move_tcp_delta" in tools and "select_skill_evidence" in tools


def test_site_needs_nothing_from_the_network(site):
    """No web font, CDN script or stylesheet in any page (theme.font: false, no downloading plugin)."""
    remote = re.compile(r'<(?:link|script|img)[^>]+(?:href|src)="(?:https?:)?//[^"]+"')
    for page in site.rglob("*.html"):
        text = page.read_text(encoding="utf-8")
        assert not remote.findall(text), (page, remote.findall(text)[:3])
        assert "fonts.googleapis" not in text and "fonts.gstatic" not in text, page


def test_tools_page_has_every_tool_and_its_schema():
    from waa.tools import imagination_registry, main_registry, skill_registry

    page = tools_reference.render()
    for reg in (main_registry(), imagination_registry(), skill_registry()):
        for d in reg:
            assert f"### `{d.name}`" in page
            assert json.dumps(d.openai_schema(), indent=2).splitlines()[3].strip() in page


def test_command_checker_refuses_what_the_parser_does_not_have():
    assert hooks.check_line("waa run robosuite/lift --pilot openai --model m") == []
    assert hooks.check_line("waa skills list|validate --skills seed") == []
    assert hooks.check_line("accelerate launch -m waa.cli train --dataset d --base-model b --out o") == []
    assert hooks.check_line("waa run robosuite/lift --no-such-flag") == ["`waa run` has no flag --no-such-flag"]
    assert "no such command" in hooks.check_line("waa skills forget")[0]
    assert "no such Makefile target" in hooks.check_line("make nowhere")[0]
    flags = cli_reference.command_flags()
    assert "--imagination-base-url" in flags[("eval",)] and "--reviewer-model" in flags[("skills", "learn")]


def test_results_pages_come_from_results_files_with_provenance(tmp_path):
    pages = results_pages.render()
    assert "results/index.md" in pages
    for path in sorted((ROOT / "results").glob("*.json")):
        assert f"`results/{path.name}`" in pages["results/index.md"]
    doc = json.loads((ROOT / "results" / "scripted_robosuite.json").read_text(encoding="utf-8"))
    del next(iter(doc["runs"].values()))["command"]
    (tmp_path / "bad.json").write_text(json.dumps(doc), encoding="utf-8")
    with pytest.raises(results_pages.ResultsError, match="lacks command"):
        results_pages.render(tmp_path)


@pytest.mark.parametrize("name", ["README.md", "docs/README-front-door.md"])
def test_readme_commands_exist(name):
    """The README's `waa` / `make` commands are checked as the site's pages are."""
    path = ROOT / name
    if not path.exists():
        pytest.skip(f"no {name}")
    problems = [p for line in hooks._snippets(path.read_text(encoding="utf-8")) for p in hooks.check_line(line)]
    assert problems == []
