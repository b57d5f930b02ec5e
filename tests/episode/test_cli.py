"""`waa run` / `waa eval` / `waa canvas`: flags generated from the document, one-line usage errors."""

import json

import pytest

from waa.cli import main


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["run", "robosuite/lift", "--profile", "bogus"], "unknown coordinate profile 'bogus'"),
        (["run", "robosuite/lift", "--max-turns", "-3"], "max_turns must be >= 1, got -3"),
        (["run", "robosuite/lift", "--pilot", "openai"], "needs a model"),
        (["run", "--turn", "3"], "--turn needs --branch"),
        (["canvas", "robosuite/lift", "--source", "lidar"], "unknown point-cloud source 'lidar'"),
        (["canvas", "robosuite/lift", "--panel-size", "40"], "--panel-size: expected an integer >= 64"),
        (["eval", "--tasks", "robosuite/lift", "--grounding", "oracle"], "unknown grounding backend"),
        (["run", "--branch", "/nonexistent/run", "--turn", "2"], "--branch: /nonexistent/run does not exist"),
    ],
)
def test_invalid_flags_are_one_error_line(argv, match, capsys):
    """An invalid value is one `waa <command>: error: ...` line and exit code 2, never a traceback."""
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith(f"waa {argv[0]}: error:") and "Traceback" not in err
    assert match in err


def test_invalid_config_file_is_one_error_line(tmp_path, capsys):
    """A config file with an unknown or wrong field fails the same way as a flag."""
    bad = tmp_path / "bad.yaml"
    bad.write_text("task: robosuite/lift\nharness:\n  control:\n    max_turn: 5\n")
    assert main(["run", "--config", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("waa run: error:") and "max_turn" in err and len(err.splitlines()) == 1


def test_config_file_and_flags_give_the_same_document(tmp_path):
    """`--config FILE` and the equivalent flags resolve to the same document; flags override the file."""
    flags = ["robosuite/lift", "--init", "2", "--profile", "norm_xy_1000", "--max-turns", "7", "--no-finish-task"]
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    assert main(["run", *flags, "--save-config", str(a)]) == 0
    assert main(["run", "--config", str(a), "--save-config", str(b)]) == 0
    assert json.loads(a.read_text()) == json.loads(b.read_text())
    doc = json.loads(a.read_text())
    assert doc["harness"]["control"]["max_turns"] == 7 and doc["harness"]["finish_task"] is False
    c = tmp_path / "c.json"
    assert main(["run", "--config", str(a), "--max-turns", "9", "--save-config", str(c)]) == 0
    assert json.loads(c.read_text())["harness"]["control"]["max_turns"] == 9


def test_panel_size_flag_sets_the_canvas_panels(tmp_path):
    """`--panel-size` reaches the workspace: `waa canvas` writes panels of that edge."""
    from PIL import Image

    small, large = tmp_path / "small.png", tmp_path / "large.png"
    assert main(["canvas", "robosuite/lift", "--panel-size", "96", "--out", str(small)]) == 0
    assert main(["canvas", "robosuite/lift", "--panel-size", "192", "--out", str(large)]) == 0
    (ws, hs), (wl, hl) = Image.open(small).size, Image.open(large).size
    assert wl - ws == 2 * 96 and hl - hs == 2 * 96  # two panels per row and per column
    doc = tmp_path / "doc.json"
    assert main(["run", "robosuite/lift", "--panel-size", "512", "--save-config", str(doc)]) == 0
    assert json.loads(doc.read_text())["harness"]["workspace"]["panel_size"] == 512


def test_config_file_and_flags_run_identical_episodes(tmp_path):
    """A short episode from `--config` and one from the same flags make the same calls and record the same config."""
    flags = ["robosuite/lift", "--init", "5", "--max-turns", "3"]
    cfg = tmp_path / "ep.yaml"
    assert main(["run", *flags, "--save-config", str(cfg)]) == 0
    main(["run", *flags, "--out", str(tmp_path / "flags")])
    main(["run", "--config", str(cfg), "--out", str(tmp_path / "file")])
    runs = []
    for name in ("flags", "file"):
        ep = json.loads((tmp_path / name / "episode.json").read_text())
        turns = [json.loads(line) for line in (tmp_path / name / "turns.jsonl").read_text().splitlines()]
        ep["config"].pop("out")
        runs.append((ep["config"], [(t["call"]["name"], t["call"]["arguments"]) for t in turns]))
    assert runs[0] == runs[1] and len(runs[0][1]) == 3


def test_unknown_pilot_option_is_one_error_line(tmp_path, capsys):
    """A pilot option the pilot does not take is found before the episode starts: one error line, exit 2."""
    argv = ["run", "robosuite/lift", "--pilot-option", "nonsense=1", "--out", str(tmp_path / "run")]
    assert main(argv) == 2
    out, err = capsys.readouterr()
    err = err.strip()
    assert err.startswith("waa run: error: --pilot-option nonsense=1:") and len(err.splitlines()) == 1
    assert not out and not (tmp_path / "run").exists()
