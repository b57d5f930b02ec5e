"""Every flag of every `waa` command answers a bad value with one error line, before any work starts.

The cases are generated from the flag tables: :func:`waa.cli.build_parser`'s subcommands (and
theirs: ``skills validate``, ``sft export``), their actions, the typed flag values of
:mod:`waa.config_flags` (their bounds, path kinds, patterns) and, for the flags generated from the
episode document, the config classes that hold the fields. A flag added later is covered without
touching this file; one whose bad values cannot be derived (an untyped number, a type this file
does not know) fails here until it declares what it accepts.

Each case runs ``waa.cli.main`` in-process with a good baseline command line plus one bad value and
expects exit code 2, stderr of exactly one ``waa CMD: error: ...`` line that names the flag and the
value (a refused path names itself), no traceback, and nothing started: building a
simulator, running an episode, starting a process, opening a socket or training raises
:class:`Started` (a ``BaseException``, so no handler on the way can swallow it).
"""

from __future__ import annotations

import argparse
import dataclasses
import re
import socket
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from waa.cli import build_parser, main
from waa.config_codec import ConfigError, from_dict
from waa.config_flags import (
    FloatArg,
    HostArg,
    IntArg,
    KeyValueArg,
    LookupArg,
    PathArg,
    PatternArg,
    field_of,
)
from waa.episode.config import EpisodeConfig

#: Flags whose every value is acceptable text: they have no bad value (each with why).
FREE_TEXT: dict[tuple[str, str], str] = {
    # generated from the episode document: model names are whatever the endpoint serves
    ("*", "models.main.model"): "a model name",
    ("*", "models.imagination.model"): "a model name (or none)",
    ("*", "models.grounding.model"): "a model name",
    ("*", "models.skill.model"): "a model name",
    ("skills learn", "--model"): "a model name",
    ("skills learn", "--learner-model"): "a model name",
    ("skills learn", "--reviewer-model"): "a model name",
    ("skills learn", "--editor-model"): "a model name",
    ("skills capture", "--caption"): "what the crop shows, in words",
    ("skills capture", "--holds"): "what holds in the state, in words",
    ("skills capture", "--check"): "an outcome check, in words",
}

#: Placeholders of paths, made in each test's own folder (see :func:`_materialise`).
EXISTING_DIR, EXISTING_FILE, MISSING, GARBAGE, UNDER_A_FILE = "<dir>", "<file>", "<missing>", "<garbage>", "<under>"

#: Values of the required flags (and of flags a baseline needs to get as far as its work); the
#: placeholders ``<dir:NAME>`` / ``<new:NAME>`` are an existing empty folder / a fresh path in the test's folder.
GOOD: dict[str, dict[str, list[str]]] = {
    "snapshot": {"task": ["robosuite/lift"], "--out": ["<new:snap>"]},
    "canvas": {"cfg:task": ["robosuite/lift"], "--out": ["<new:canvas.png>"]},
    "run": {"cfg:task": ["robosuite/lift"], "--out": ["<new:run>"]},
    "eval": {"--tasks": ["robosuite/lift"], "--episodes": ["1"], "--out": ["<new:eval>"]},
    "report": {"run_dir": ["<dir:results>"]},
    "compare": {"run_a": ["<dir:results>"], "run_b": ["<dir:results_b>"]},
    "skills show": {"name": ["pick_place"]},
    "skills capture": {
        "run_dir": ["<dir:episode>"],
        "--turn": ["1"],
        "--panel": ["now"],
        "--to": ["pick_place/grasped"],
        "--library": ["<dir:library>"],
    },
    "skills segment": {"run_dir": ["<dir:episode>"]},
    "skills learn": {
        "--demos": ["<dir:episode>"],
        "--library": ["<new:library>"],
        "--from": ["seed"],
        "--model": ["test-model"],  # a local endpoint (never reached): the roles need a model to get to the demos
        "--base-url": ["http://127.0.0.1:9/v1"],
    },
    "skills diff": {"v1": ["1"], "v2": ["2"], "--library": ["<dir:library>"]},
    "sft export": {"runs": ["<dir:episode>"], "--out": ["<new:dataset>"]},
    "export lerobot": {"runs": ["<dir:episode>"], "--out": ["<new:lerobot>"]},
    "export rerun": {"run": ["<dir:episode>"], "--out": ["<new:ep.rrd>"]},
    "sft review": {"dataset": ["<dir:dataset_in>"]},
    "sft tiny-model": {"--out": ["<new:tiny>"]},
    "train": {"--dataset": ["<dir:dataset_in>"], "--base-model": ["<dir:model>"], "--out": ["<new:adapter>"]},
}


class Started(BaseException):
    """Expensive work began: a bad value got past every check."""


@dataclasses.dataclass(frozen=True)
class Case:
    """One command line: ``command``'s baseline with ``action`` given ``value`` (a literal or a path placeholder)."""

    command: str
    key: str  # the action's first option string, or a positional's dest
    option: str | None  # None for a positional
    value: str  # the bad value, or a placeholder of a bad path
    why: str
    valueless: bool = False  # a flag that takes no value, given one as --flag=VALUE

    @property
    def id(self) -> str:
        return f"{self.command}|{self.key}={self.value}|{self.why}"


def leaf_parsers(parser: argparse.ArgumentParser, path: tuple[str, ...] = ()) -> Iterator[tuple[str, Any]]:
    """``(command, parser)`` of every runnable (sub)command."""
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs:
        yield " ".join(path), parser
    for action in subs:
        for name, sub in action.choices.items():
            yield from leaf_parsers(sub, (*path, name))


def value_actions(parser: argparse.ArgumentParser) -> list[argparse.Action]:
    """The parser's flags and positionals (not ``--help``, not a subcommand choice)."""
    skip = (argparse._HelpAction, argparse._SubParsersAction, argparse._VersionAction)
    return [a for a in parser._actions if not isinstance(a, skip)]


def _key(action: argparse.Action) -> str:
    return action.option_strings[0] if action.option_strings else action.dest


def _config_path(action: argparse.Action) -> str | None:
    """The document path of a flag generated from the episode config (``harness.control.max_turns``)."""
    return action.dest.removeprefix("cfg:") if action.dest.startswith("cfg:") else None


def _is_free_text(command: str, action: argparse.Action) -> bool:
    path = _config_path(action)
    return ("*", path or "") in FREE_TEXT or (command, _key(action)) in FREE_TEXT


def _refused_by_pattern(t: PatternArg) -> list[str]:
    """Values outside a pattern flag's pattern (at least one, else the pattern accepts everything)."""
    candidates = ["", "bad value/with spaces!", "../up", "-"]
    refused = [c for c in candidates if not t.pattern.fullmatch(c)]
    assert refused, f"{t.accepts}: its pattern accepts every candidate; give it a narrower one or list it as free text"
    return refused[:2]


def _int_values(t: IntArg) -> list[tuple[str, str]]:
    out = [("abc", "not an integer"), ("1.5", "not an integer")]
    if t.lo is not None and t.lo - 1 not in t.also:
        out.append((str(t.lo - 1), "below the range"))
    if t.also and min(t.also) - 1 != (t.lo - 1 if t.lo is not None else None):
        out.append((str(min(t.also) - 1), "below the range"))
    if t.hi is not None:
        out.append((str(t.hi + 1), "above the range"))
    return out


def _float_values(t: FloatArg) -> list[tuple[str, str]]:
    out = [("abc", "not a number"), ("nan", "not finite"), ("inf", "not finite")]
    if t.lo is not None:
        out.append((f"{t.lo:g}" if t.lo_open else f"{t.lo - 1:g}", "below the range"))
    if t.hi is not None:
        out.append((f"{t.hi:g}" if t.hi_open else f"{t.hi + 1:g}", "above the range"))
    return out


def _path_values(t: PathArg) -> list[tuple[str, str]]:
    if t.output:
        wrong = EXISTING_FILE if t.kind == "dir" else EXISTING_DIR
        return [(wrong, f"an existing {'file' if t.kind == 'dir' else 'folder'}"), (UNDER_A_FILE, "under a file")]
    out = [(MISSING, "missing")]
    if t.kind == "dir":
        out.append((GARBAGE, "a file, not a folder"))
    else:
        out.append((GARBAGE, "a file of garbage"))
    if t.kind == "file":
        out.append((EXISTING_DIR, "a folder, not a file"))
    if t.suffixes:
        out.append((EXISTING_FILE, "a file of another kind"))
    return out


def _owner_refusals(action: argparse.Action) -> list[tuple[str, str]]:
    """Numbers a generated flag must refuse: those the config class holding its field refuses, and
    (the document's rule, for a field whose flag declares no type of its own) negative ones."""
    path = _config_path(action)
    if path is None or not isinstance(action.type, IntArg | FloatArg):
        return []
    owner, f = field_of(EpisodeConfig, path)
    declared = "type" in f.metadata["flag"]
    out = []
    for value in (-1, 0, 1, 8, 63):
        if action.type.lo is not None and value < action.type.lo:
            continue  # below the flag type's own bound: a case of its own already
        try:
            from_dict(owner, {f.name: value})
        except ConfigError:
            out.append((str(value), f"refused by {owner.__name__}"))
            continue
        if value < 0 and not declared:
            out.append((str(value), "negative"))
    return out


def bad_values(command: str, action: argparse.Action) -> list[tuple[str, str]]:
    """``(value, why)`` for every bad value of ``action``; ``[]`` for free text."""
    t = action.type
    if action.nargs == 0:
        return [("x", "a value given to a flag that takes none")]
    out: list[tuple[str, str]] = []
    if action.choices is not None:
        out.append(("no-such-choice", "not one of the choices"))
    if isinstance(t, IntArg):
        out += _int_values(t)
    elif isinstance(t, FloatArg):
        out += _float_values(t)
    elif isinstance(t, PathArg):
        out += _path_values(t)
    elif isinstance(t, KeyValueArg):
        out += [("no-equals", "not key=value"), ("=1", "an empty key")]
    elif isinstance(t, PatternArg):
        out += [(v, "outside its pattern") for v in _refused_by_pattern(t)]
    elif isinstance(t, HostArg):
        out.append(("bad host!", "not a host"))
    elif isinstance(t, LookupArg):
        out.append(("no-such-value", "an unknown name"))
    elif t in (None, str):
        if action.choices is None and not _is_free_text(command, action):
            out.append(("no-such-value", "a value its command must refuse"))
    else:
        pytest.fail(
            f"waa {command} {_key(action)}: no bad value can be derived for type {t!r}; use a type of "
            "waa.config_flags (IntArg / FloatArg with bounds, PathArg, LookupArg ...) or list it in FREE_TEXT"
        )
    out += [v for v in _owner_refusals(action) if v not in out]
    return out


def all_cases() -> list[Case]:
    """Every (flag, bad value) of every command."""
    cases = []
    for command, parser in leaf_parsers(build_parser()):
        for action in value_actions(parser):
            option = action.option_strings[0] if action.option_strings else None
            for value, why in bad_values(command, action):
                cases.append(Case(command, _key(action), option, value, why, action.nargs == 0))
    return cases


CASES = all_cases()


def _materialise(token: str, root: Path) -> str:
    """A placeholder as a real path under ``root`` (anything else as it is)."""
    if token.startswith("<dir:"):
        p = root / "good" / token[5:-1]
        p.mkdir(parents=True, exist_ok=True)
        return str(p)
    if token.startswith("<new:"):
        return str(root / "good" / "new" / token[5:-1])
    if token == EXISTING_DIR:
        (root / "a_folder").mkdir(exist_ok=True)
        return str(root / "a_folder")
    if token == EXISTING_FILE:
        (root / "a_file.txt").write_text("text\n")
        return str(root / "a_file.txt")
    if token == MISSING:
        return str(root / "no_such_path")
    if token == UNDER_A_FILE:
        (root / "a_file.txt").write_text("text\n")
        return str(root / "a_file.txt" / "inside")
    return token  # a literal (GARBAGE is made by _garbage, with the suffix the flag wants)


def _garbage(root: Path, action: argparse.Action) -> str:
    """A file of bytes no reader can use, with the first suffix the flag asks for."""
    t = action.type
    suffix = t.suffixes[0] if isinstance(t, PathArg) and t.suffixes else ".bin"
    p = root / f"garbage{suffix}"
    p.write_bytes(b"\x89\x00\xff not what was asked for {[<\n")
    return str(p)


def _action(command: str, key: str) -> argparse.Action:
    parser = dict(leaf_parsers(build_parser()))[command]
    return next(a for a in value_actions(parser) if _key(a) == key)


def command_line(case: Case | None, command: str, root: Path) -> tuple[list[str], str]:
    """The argv of ``case`` (``None``: the baseline alone) and the bad value as it appears in it."""
    parser = dict(leaf_parsers(build_parser()))[command]
    good = GOOD.get(command, {})
    argv: list[str] = command.split()
    shown = ""
    tail: list[str] = []
    for action in value_actions(parser):
        key = _key(action)
        if case is not None and key == case.key:
            value = _garbage(root, action) if case.value == GARBAGE else _materialise(case.value, root)
            shown = value
            if case.valueless:
                tail.append(f"{case.option}={value}")
            elif case.option:
                tail += [case.option, value]
            else:
                argv.append(value)
            continue
        if key in good:
            values = [_materialise(v, root) for v in good[key]]
            if action.option_strings:
                tail += [key, *values]
            else:
                argv += values
        else:
            needed = action.required if action.option_strings else action.nargs not in ("?", "*")
            assert not needed, f"waa {command}: give the required {key} a good value in GOOD"
    return argv + tail, shown


@pytest.fixture
def nothing_starts(monkeypatch, tmp_path):
    """Every kind of expensive work raises :class:`Started`; the test runs in its own folder."""
    import waa.episode.branch
    import waa.episode.loop
    import waa.eval.local
    import waa.eval.ray_backend
    import waa.train.tiny
    import waa.train.trainer
    from waa.world.sim import SimWorld

    def started(what: str):
        def refuse(*args: Any, **kwargs: Any) -> Any:
            raise Started(what)

        return refuse

    monkeypatch.chdir(tmp_path)
    for env in ("WAA_MODEL", "WAA_BASE_URL"):
        monkeypatch.delenv(env, raising=False)
    monkeypatch.setattr(SimWorld, "__init__", started("a simulator was built"))
    monkeypatch.setattr(waa.episode.loop, "run_episode", started("an episode ran"))
    monkeypatch.setattr(waa.episode.branch, "run_episode", started("a branch ran"))
    monkeypatch.setattr(waa.eval.local.LocalBackend, "run", started("eval episodes were started"))
    monkeypatch.setattr(waa.eval.ray_backend.RayBackend, "run", started("eval episodes were started on Ray"))
    popen = subprocess.Popen.__init__

    def no_python_process(self: subprocess.Popen, args: Any, *rest: Any, **kwargs: Any) -> None:
        # episode workers are Python processes; a library's own probe at import (h5py asks `uname -p`) is no work
        first = str(args if isinstance(args, str | bytes | Path) else args[0])
        if "python" in Path(first).name or first == sys.executable:
            raise Started(f"a process was started: {args}")
        popen(self, args, *rest, **kwargs)

    monkeypatch.setattr(subprocess.Popen, "__init__", no_python_process)
    monkeypatch.setattr(socket.socket, "bind", started("a socket was bound"))
    monkeypatch.setattr(socket.socket, "connect", started("a connection was opened"))
    try:
        from waa.gui.server import GuiServer
    except ImportError:  # without the gui extra `waa gui` refuses to start at all
        pass
    else:
        monkeypatch.setattr(GuiServer, "__init__", started("the GUI server was made"))
    monkeypatch.setattr(waa.train.trainer, "train", started("training began"))
    monkeypatch.setattr(waa.train.tiny, "build_tiny_model", started("a model was built"))
    return tmp_path


def test_the_generated_cases_cover_every_command():
    """The generation reaches every subcommand (nested ones too) and several hundred (flag, value) pairs."""
    commands = {c.command for c in CASES}
    assert {"run", "eval", "canvas", "skills validate", "skills learn", "sft export", "train", "gui"} <= commands
    assert len(CASES) > 300


@pytest.mark.parametrize("case", CASES, ids=lambda c: c.id)
def test_a_bad_value_is_one_error_line_and_nothing_starts(case, nothing_starts, capsys):
    """A bad value: exit 2, one `waa CMD: error:` line naming the flag and the value, no traceback, no work."""
    argv, shown = command_line(case, case.command, nothing_starts)
    try:
        rc = main(argv)
    except Started as e:
        pytest.fail(f"`waa {' '.join(argv)}` was not refused: {e}")
    err = capsys.readouterr().err
    assert "Traceback" not in err, err
    assert rc == 2, f"`waa {' '.join(argv)}` exited {rc}:\n{err}"
    errors = [line for line in err.splitlines() if line.startswith("waa ") and ": error: " in line]
    assert len(errors) == 1, f"`waa {' '.join(argv)}` printed {len(errors)} error lines:\n{err}"
    line = errors[0]
    assert line.startswith(f"waa {case.command}: error: "), line
    assert err.strip().splitlines() == [line], f"more than the error line:\n{err}"
    assert shown in line, f"the error line does not show the value {shown!r}: {line}"
    if case.option and not shown.startswith(str(nothing_starts)):  # a refused path names itself
        option = _action(case.command, case.key).option_strings
        assert any(o in line for o in option), f"the error line does not name {case.option}: {line}"


#: Baselines that get as far as their work (which the fixture refuses): the proof that each case's
#: refusal comes from its one bad value, and that the fixture does catch the work.
REACHES_WORK = ("snapshot", "canvas", "run", "eval", "gui", "sft tiny-model", "train")


@pytest.mark.parametrize("command", REACHES_WORK)
def test_the_baseline_alone_reaches_the_work(command, nothing_starts):
    """Without a bad value the same command line gets past every check to the work itself."""
    if command == "train":
        (nothing_starts / "good" / "dataset_in" / "hf").mkdir(parents=True)
        (nothing_starts / "good" / "model").mkdir(parents=True)
        (nothing_starts / "good" / "model" / "config.json").write_text("{}")
    argv, _ = command_line(None, command, nothing_starts)
    with pytest.raises(Started, match="."):
        main(argv)


def _one_error_line(rc: int, err: str, command: str) -> str:
    assert "Traceback" not in err and rc == 2, f"exit {rc}:\n{err}"
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"waa {command}: error: "), err
    return lines[0]


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["run", "robosuite/lift", "--pilot-option", "foo"], "argument --pilot-option: expected key=value"),
        (["run", "robosuite/lift", "--pilot-option", "foo=1"], "--pilot-option foo=1: .*'foo'"),
        (["run", "robosuite/lift", "--pilot-option", "max_grasp_seeds=0"], "max_grasp_seeds=0: max_grasp_seeds >= 1"),
        (["run", "robosuite/lift", "--pilot-option", "api_key=sk-1"], "api_key look like secrets"),
        (["eval", "--tasks", "robosuite/lift", "--pilot-option", "foo=1"], "--pilot-option foo=1: "),
        (["run", "robosuite/lift", "--init", "50"], "init index 50 is out of range for robosuite/lift: valid .*0..49"),
        (["canvas", "robosuite/lift", "--init", "50"], "valid indices are 0..49"),
        (["snapshot", "robosuite/lift", "--init", "50", "--out", "snap"], "valid indices are 0..49"),
        (["gui", "robosuite/lift", "--init", "50"], "valid indices are 0..49"),
        (["eval", "--tasks", "robosuite/lift", "--episodes", "2", "--inits", "3"], "--inits gives 1 indices"),
        (["run", "robosuite/lift", "--pilot", "openai"], "--pilot openai needs a model"),
    ],
)
def test_a_value_bad_only_with_the_others_is_refused_before_work(argv, match, nothing_starts, capsys):
    """Values bad for the task or the pilot they go with (an init it lacks, an option it does not take): one line."""
    rc = main(argv)
    line = _one_error_line(rc, capsys.readouterr().err, argv[0])
    assert re.search(match, line), line
    assert not (nothing_starts / "snap").exists()  # nothing written before the refusal


def test_main_reports_the_projects_errors_and_lets_a_bug_through(monkeypatch, capsys):
    """A refused recorded file or config value raised inside a command is one line; any other exception is a bug."""
    import waa.world.registry
    from waa.traces.errors import TraceFormatError

    def refuse(suite):
        raise TraceFormatError("runs/x/turns.jsonl:3: not a JSON object")

    monkeypatch.setattr(waa.world.registry, "all_tasks", refuse)
    line = _one_error_line(main(["tasks"]), capsys.readouterr().err, "tasks")
    assert line == "waa tasks: error: runs/x/turns.jsonl:3: not a JSON object"

    def bug(suite):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(waa.world.registry, "all_tasks", bug)
    with pytest.raises(ZeroDivisionError, match="a bug"):
        main(["tasks"])
