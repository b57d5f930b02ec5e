"""`waa eval --skills`: every results row and trace names the library, and the tables label the run by it."""

from __future__ import annotations

import json

from tests.agents.openai_server import FakeOpenAI, completion
from waa.cli import main
from waa.eval import read_rows
from waa.skills import SkillLibrary, seed_path


def test_eval_with_the_seed_skills_records_the_library(tmp_path):
    """One real episode with a model pilot that finishes at once: row, episode.json and tables name seed v1 + hash."""
    with FakeOpenAI(lambda req: completion("OBSERVED: -\nINTENT: stop", [("finish_task", {"success": False})])) as srv:
        argv = ["eval", "--tasks", "robosuite/lift", "--episodes", "1", "--pilot", "openai", "--model", "m"]
        argv += ["--base-url", srv.base_url, "--imagination-model", "none", "--skills", "seed", "--no-bar"]
        assert main([*argv, "--out", str(tmp_path / "ev")]) == 0
    info = SkillLibrary.load(seed_path()).info
    (row,) = read_rows(tmp_path / "ev")
    assert row.status == "finished" and row.skills == {"name": "seed", "version": info.version, "hash": info.hash}
    episode = json.loads((tmp_path / "ev" / row.folder / "episode.json").read_text())
    assert episode["config"]["skills"]["hash"] == info.hash
    assert "seed skills (seed v1, sha256:" in (tmp_path / "ev" / "tables.md").read_text()
