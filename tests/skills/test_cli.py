"""`waa skills list | show | validate | capture` from the command line: exit codes and FILE:LINE problems."""

from __future__ import annotations

from tests.skills.skill_folders import copy_library, line_of, replace_in
from waa.cli import main
from waa.traces import EpisodeInfo, EpisodeWriter


def test_validate_seed_ok_and_broken_folder_exits_nonzero(tmp_path, capsys):
    """validate: 0 and a summary for the seed library; 1 and one FILE:LINE line per problem for a broken one."""
    assert main(["skills", "validate"]) == 0
    assert "ok: 8 skill(s) valid" in capsys.readouterr().out
    root = copy_library(tmp_path)
    md = root / "stack" / "SKILL.md"
    replace_in(md, "provenance:\n  source: seed", "provenance:\n  source: dreamt")
    replace_in(md, "## Recover", "## Retry")
    assert main(["skills", "validate", str(root)]) == 1
    err = capsys.readouterr().err
    assert f"{md}:{line_of(md, 'provenance:')}: 'provenance' needs 'source: '" in err
    assert f"{md}:{line_of(md, '## Retry')}: unknown section '## Retry'" in err
    assert "waa skills validate: 3 problem(s)" in err  # + the missing '## Recover'
    assert main(["skills", "validate", str(root / "pick_place")]) == 0  # one skill folder


def test_list_and_show(capsys):
    """list names every skill with its version; show prints the text and the state cards."""
    assert main(["skills", "list"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("library seed version 1 sha256:") and "library expert version 1" in out
    assert (
        "turn_stove_knob" in out.split("library expert")[1] and "turn_stove_knob" not in out.split("library expert")[0]
    )
    assert main(["skills", "show", "restack", "--skills", "expert"]) == 0
    out = capsys.readouterr().out
    assert "SKILL restack (version 1)" in out and "- top_cleared:" in out
    assert main(["skills", "show", "restak"]) == 2
    assert "Did you mean 'restack'" in capsys.readouterr().err


def test_capture_from_a_trace_without_calibration_is_refused(tmp_path, capsys):
    """A turn recorded without its Canvas panels cannot be cropped, and says so."""
    import numpy as np

    run = tmp_path / "old"
    with EpisodeWriter(run, EpisodeInfo("t", 0, "i", {"name": "x"})) as w:
        w.record_turn(prompt="p", call={"name": "n"}, feedback={"ok": True}, canvas=np.zeros((8, 8, 3), np.uint8))
        w.finish(False)
    lib = copy_library(tmp_path)
    argv = ["skills", "capture", str(run), "--turn", "1", "--panel", "now", "--to", "stack/stacked"]
    code = main([*argv, "--library", str(lib)])
    assert code == 2 and "has no Canvas calibration" in capsys.readouterr().err
