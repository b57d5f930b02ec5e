"""The registry of ``waa`` subcommands and what they share: registration, one-line errors, lookups.

A room that offers a subcommand (``waa skills``, ``waa sft``, ``waa export`` ...) registers it here
with :func:`command`; :mod:`waa.cli` imports those rooms and builds the parser from
:data:`COMMANDS`. So the CLI imports the subcommands and no room imports the CLI.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import NoReturn

from waa.config_flags import LookupArg, importable_module

Command = Callable[[argparse.Namespace], int]
#: Every registered subcommand: ``name -> (declare its flags, run it)``, in registration order.
COMMANDS: dict[str, tuple[Callable[[argparse.ArgumentParser], None], Command]] = {}


def command(name: str, add_args: Callable[[argparse.ArgumentParser], None]):
    """Register a subcommand: ``add_args`` declares its flags, the function runs it."""

    def deco(fn: Command) -> Command:
        COMMANDS[name] = (add_args, fn)
        return fn

    return deco


def one_line(exc: BaseException) -> str:
    """The message of ``exc`` on one line (a message that spans lines is joined with '; ')."""
    text = exc.args[0] if isinstance(exc, KeyError) and type(exc).__str__ is KeyError.__str__ and exc.args else exc
    return "; ".join(line.strip() for line in str(text).splitlines() if line.strip()) or type(exc).__name__


class Parser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose refusal is one line, ``waa CMD: error: ...`` (no usage block before it);
    its subcommands' parsers are of this class too."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


# The registry is read only when a flag is parsed, so `waa --help` does not load the simulators.
def _task(name: str) -> str:
    from waa.world import get_task

    return get_task(name).name


def _suite(name: str) -> str:
    from waa.world import all_tasks

    all_tasks(name)  # an unknown suite lists the suites
    return name


#: Flag types shared by the subcommands: names checked against the registries when the flag is parsed.
TASK = LookupArg(_task, "a task name (see `waa tasks`)")
SUITE = LookupArg(_suite, "a suite or suite prefix (see `waa tasks`)")
MODULE = LookupArg(importable_module, "an importable module")
