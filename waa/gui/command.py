"""``waa gui [TASK] [--init N] [--host 127.0.0.1] [--port P]``: serve the Canvas-GUI and print its URL.

By default the GUI listens on this machine only. Any other ``--host`` (anything but ``127.0.0.1``,
``::1`` or ``localhost``) needs ``--allow-remote``: whoever can reach the address and holds the
printed token may then pilot the robot and read the runs folder's episodes, so a warning says so.
"""

from __future__ import annotations

import argparse
import sys

from waa.gui.auth import LOOPBACK, new_token


def host_warning(host: str, allow_remote: bool) -> str | None:
    """The warning to print for listening on ``host``, ``None`` for this machine only.

    Raises:
        ValueError: For an address other machines may reach, without ``allow_remote``.
    """
    if host in LOOPBACK:
        return None
    if not allow_remote:
        raise ValueError(
            f"--host {host} lets other machines reach the GUI; add --allow-remote to listen there "
            "(or leave --host out: 127.0.0.1, this machine only)"
        )
    return (
        f"listening on {host}: the access token is the only protection; anyone who can reach this "
        "address and has the URL may pilot the robot and read the recorded episodes"
    )


def add_gui_args(p: argparse.ArgumentParser) -> None:
    from waa.commands import TASK
    from waa.config_flags import HostArg, IntArg, PathArg
    from waa.episode.cli import PILOT

    p.add_argument(
        "task", nargs="?", default="robosuite/lift", type=TASK, help="task of the live episode (default robosuite/lift)"
    )
    p.add_argument("--init", type=IntArg(0), default=0, help="init-state index (default 0)")
    p.add_argument(
        "--host",
        default="127.0.0.1",
        type=HostArg(),
        help="address to listen on (default 127.0.0.1: this machine only)",
    )
    p.add_argument(
        "--allow-remote",
        action="store_true",
        help="allow a --host other machines can reach (the access token is then the only protection)",
    )
    p.add_argument("--port", type=IntArg(0, 65535), default=8765, help="port (default 8765; 0 picks a free one)")
    p.add_argument(
        "--pilot", default="human", type=PILOT, help="who starts piloting: human (default) or an agent pilot to watch"
    )
    p.add_argument(
        "--out",
        default="runs/gui",
        type=PathArg("dir", output=True),
        help="folder for the GUI's episode traces (default runs/gui)",
    )
    p.add_argument(
        "--runs",
        default="runs",
        type=PathArg("dir", output=True),
        help="folder whose recorded episodes the page may open (default runs)",
    )
    p.add_argument("--max-turns", type=IntArg(1), default=200, help="turn budget of a GUI episode (default 200)")


def gui_command(args: argparse.Namespace) -> int:
    try:
        from waa.gui.server import GuiServer
        from waa.gui.session import GuiConfig, GuiSession
    except ImportError as e:
        print(f"waa gui: error: the GUI needs its extra: pip install -e '.[gui]' ({e})", file=sys.stderr)
        return 2
    from waa.harness import HarnessConfig
    from waa.workspace.control import ControlConfig
    from waa.world.errors import WorldError
    from waa.world.registry import get_task

    try:
        warning = host_warning(args.host, args.allow_remote)
    except ValueError as e:
        print(f"waa gui: error: {e}", file=sys.stderr)
        return 2
    if warning:
        print(f"waa gui: warning: {warning}", file=sys.stderr, flush=True)
    try:
        get_task(args.task).check_init_index(args.init)  # refused before anything is served
        config = GuiConfig(task=args.task, init=args.init, out_root=args.out, runs_root=args.runs)
        harness = HarnessConfig(control=ControlConfig(max_turns=args.max_turns, max_physical_ops=args.max_turns))
        server = GuiServer(GuiSession(config, harness), new_token(), args.host, args.port)
    except (ValueError, OSError, WorldError) as e:
        print(f"waa gui: error: {e}", file=sys.stderr)
        return 2
    server.session.start(args.pilot)
    print(f"waa gui {args.task} --init {args.init}: open {server.url}", flush=True)
    print(f"traces go to {args.out}/; Ctrl-C stops the server", flush=True)
    try:
        server.run()
    finally:
        server.session.stop(timeout=5)
    return 0
