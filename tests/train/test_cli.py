"""The `waa sft` and `waa train` commands: output, and clear errors on bad input."""

from waa.cli import main


def test_tiny_model_command(tmp_path, capsys):
    """`waa sft tiny-model` writes a loadable folder and prints it."""
    assert main(["sft", "tiny-model", "--family", "qwen3_vl", "--out", str(tmp_path / "m")]) == 0
    assert (tmp_path / "m" / "config.json").is_file() and str(tmp_path / "m") in capsys.readouterr().out


def test_export_command_reports_counts(lift_run, tmp_path, capsys):
    """`waa sft export` prints the examples per split and where the card is."""
    assert main(["sft", "export", str(lift_run), "--out", str(tmp_path / "ds")]) == 0
    out = capsys.readouterr().out
    assert "train" in out and "README.md" in out and (tmp_path / "ds" / "README.md").is_file()


def test_errors_exit_2_with_a_message(tmp_path, capsys):
    """A missing run folder, an unknown family and a dataset that is not an export exit 2 and say why."""
    assert main(["sft", "export", str(tmp_path / "nope"), "--out", str(tmp_path / "ds")]) == 2
    assert "does not exist" in capsys.readouterr().err
    assert main(["sft", "tiny-model", "--family", "llava", "--out", str(tmp_path / "m")]) == 2
    assert "unknown family" in capsys.readouterr().err
    assert main(["train", "--dataset", str(tmp_path), "--base-model", str(tmp_path), "--out", str(tmp_path / "a")]) == 2
    assert "not a `waa sft export` folder" in capsys.readouterr().err
    assert (
        main(["train", "--dataset", str(tmp_path), "--base-model", str(tmp_path), "--out", "o", "--max-steps", "0"])
        == 2
    )
    assert "argument --max-steps: expected -1 or an integer >= 1, got '0'" in capsys.readouterr().err


def test_train_refuses_a_world_size_that_cannot_make_the_global_batch(tmp_path, capsys, monkeypatch):
    """`waa train --world-size 3` (global batch 4) exits 2 with the reason before anything is read or loaded."""
    monkeypatch.delenv("WORLD_SIZE", raising=False)
    argv = ["train", "--dataset", str(tmp_path), "--base-model", str(tmp_path), "--out", str(tmp_path / "a")]
    assert main([*argv, "--world-size", "3"]) == 2
    err = capsys.readouterr().err
    assert "a global batch of 4 cannot be made from 1 example(s) per device on 3 device(s)" in err
    assert not (tmp_path / "a").exists()
