"""`waa gui`: registered in the waa command, localhost by default, bad input refused before serving."""

from __future__ import annotations

import pytest

from waa.cli import build_parser, main
from waa.gui.command import host_warning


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


def test_a_host_other_machines_reach_needs_allow_remote(capsys):
    """Without --allow-remote a non-loopback --host is refused in one `waa gui: error:` line, exit 2."""
    for host in ("0.0.0.0", "192.168.1.7", "::"):
        assert main(["gui", "--host", host, "--port", "0"]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"waa gui: error: --host {host} lets other machines reach the GUI")
        assert "--allow-remote" in err and len(err.strip().splitlines()) == 1


def test_allow_remote_is_accepted_and_warns_that_the_token_is_the_only_protection(capsys):
    """With --allow-remote the host passes (the next check, the init index, is what refuses here) after a warning."""
    assert main(["gui", "robosuite/lift", "--init", "999", "--host", "0.0.0.0", "--allow-remote", "--port", "0"]) == 2
    warning, error = capsys.readouterr().err.strip().splitlines()
    assert warning.startswith("waa gui: warning: listening on 0.0.0.0: the access token is the only protection")
    assert error.startswith("waa gui: error:") and "999" in error


def test_loopback_hosts_need_no_flag_and_print_no_warning():
    """127.0.0.1, ::1 and localhost reach this machine only."""
    for host in ("127.0.0.1", "::1", "localhost"):
        assert host_warning(host, allow_remote=False) is None
    with pytest.raises(ValueError, match="add --allow-remote"):
        host_warning("10.0.0.5", allow_remote=False)
