"""`waa gui`: registered in the waa command, localhost by default, bad input refused before serving."""

from __future__ import annotations

from waa.cli import build_parser, main


def test_gui_is_a_waa_subcommand_listening_on_localhost_by_default():
    """`waa gui` parses with robosuite/lift, init 0 and 127.0.0.1 as defaults."""
    args = build_parser().parse_args(["gui"])
    assert (args.task, args.init, args.host, args.pilot) == ("robosuite/lift", 0, "127.0.0.1", "human")
    args = build_parser().parse_args(["gui", "libero_pro/spatial_swap/0", "--init", "3", "--port", "0"])
    assert (args.task, args.init, args.port) == ("libero_pro/spatial_swap/0", 3, 0)


def test_unknown_task_and_bad_init_are_refused_before_serving(capsys):
    """An unknown task names the closest ones; a negative init is refused; nothing is served (exit 2)."""
    assert main(["gui", "robosuite/lfit", "--port", "0"]) == 2
    assert "unknown task 'robosuite/lfit'" in capsys.readouterr().err
    assert main(["gui", "robosuite/lift", "--init", "-1", "--port", "0"]) == 2
    assert "argument --init: expected an integer >= 0, got '-1'" in capsys.readouterr().err
