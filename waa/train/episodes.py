"""Episode folders as ``waa sft export`` reads them: found, checked and opened through the resolver.

Traces exported for training often come from elsewhere (a paper's supplementary runs, a
colleague's folder), so every file is reached through :class:`~waa.traces.recorded.RecordedFolder`:

* discovery walks the given folders without descending into linked folders, and an
  ``episode.json`` that is a link out of its folder is not an episode;
* ``episode.json`` and ``turns.jsonl`` are read by :class:`~waa.traces.reader.EpisodeTrace` (bounded,
  finite numbers only, each record's fields typed), then checked for the further shapes the export
  relies on, so a crafted field is refused with ``FILE: reason`` instead of crashing the export;
* an exported episode must read whole: an unreadable turn line refuses the episode (a killed
  writer's partial last line only occurs in unfinished episodes, which are never exported).
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path
from typing import Any

from waa.traces.errors import RecordedDataError
from waa.traces.reader import EpisodeTrace, TraceWarning
from waa.traces.recorded import RecordedFolder, finite
from waa.traces.records import EPISODE_FILE, TURNS_FILE
from waa.train.errors import ExportError


def find_episodes(paths: list[str]) -> list[Path]:
    """Every episode folder under ``paths`` (a folder with ``episode.json``), sorted, without duplicates.

    Linked folders are not descended into and an ``episode.json`` that leads out of the given
    folder is skipped (:meth:`RecordedFolder.walk`): a run folder cannot pull in traces from elsewhere.

    Raises:
        ExportError: If a path does not exist or is not a folder, or no episode folder is found.
    """
    found: set[Path] = set()
    for p in map(Path, paths):
        if not p.exists():
            raise ExportError(f"{p} does not exist")
        if not p.is_dir():
            raise ExportError(f"{p} is not a folder (give episode folders or folders holding them)")
        runs = RecordedFolder(p)
        for rel in runs.walk(EPISODE_FILE):
            found.add(runs.root / os.path.dirname(rel) if os.path.dirname(rel) else runs.root)
    if not found:
        raise ExportError(f"no episode folders (with {EPISODE_FILE}) under {', '.join(paths)}")
    return sorted(found)


def _expect(value: Any, types: type | tuple[type, ...], where: str, what: str) -> Any:
    """``value`` if it is of ``types`` (``bool`` never counts as ``int``)."""
    ok = isinstance(value, types) and not (isinstance(value, bool) and bool not in _as_tuple(types))
    if not ok:
        names = " or ".join("null" if t is type(None) else t.__name__ for t in _as_tuple(types))
        raise RecordedDataError(f"{where}: {what} must be {names}, not {type(value).__name__}")
    return value


def _as_tuple(types: type | tuple[type, ...]) -> tuple[type, ...]:
    return types if isinstance(types, tuple) else (types,)


_OPT_DICT = (dict, type(None))
_OPT_STR = (str, type(None))
_OPT_LIST = (list, type(None))


def read_header(folder: RecordedFolder) -> dict[str, Any]:
    """``episode.json`` of ``folder``: bounded, finite, and with the fields the export reads well typed.

    Raises:
        RecordedDataError: ``FILE: reason`` for a refused file or a mistyped field.
    """
    where = folder.name(EPISODE_FILE)
    ep = finite(folder.read_json(EPISODE_FILE, "episode header"), where)
    _expect(ep, dict, where, "the episode header")
    _expect(ep.get("task", "task"), str, where, "task")
    init = _expect(ep.get("init_index", 0), int, where, "init_index")
    if init < 0:
        raise RecordedDataError(f"{where}: init_index must be >= 0, not {init}")
    _expect(ep.get("status", "unknown"), str, where, "status")
    for key in ("outcome", "pilot", "prompts", "tool_sets"):
        _expect(ep.get(key), _OPT_DICT, where, key)
    for key in ("tools", "backends"):
        _expect(ep.get(key), _OPT_LIST, where, key)
    _expect(ep.get("system_prompt"), _OPT_STR, where, "system_prompt")
    for ref, text in (ep.get("prompts") or {}).items():
        _expect(text, str, where, f"prompts[{ref!r}]")
    for ref, tools in (ep.get("tool_sets") or {}).items():
        _expect(tools, list, where, f"tool_sets[{ref!r}]")
    for i, b in enumerate(ep.get("backends") or []):
        _expect(b, dict, where, f"backends[{i}]")
    _expect((ep.get("pilot") or {}).get("name", "?"), str, where, "pilot.name")
    return ep


def _check_turn(d: Any, where: str, folder: RecordedFolder) -> None:
    """The fields of one turn record that the selection and the request read, and the paths it names."""
    _expect(d, dict, where, "a turn record")
    _expect(d.get("turn"), int, where, "turn")
    _expect(d.get("prompt", ""), _OPT_STR, where, "prompt")
    call = _expect(d.get("call"), dict, where, "call")
    _expect(call.get("name"), str, where, "call.name")
    _expect(call.get("arguments"), _OPT_DICT, where, "call.arguments")
    _expect(call.get("class"), _OPT_STR, where, "call.class")
    feedback = _expect(d.get("feedback"), dict, where, "feedback")
    _expect(feedback.get("data"), _OPT_DICT, where, "feedback.data")
    _expect(d.get("pilot_output"), _OPT_STR, where, "pilot_output")
    recorded = _expect(d.get("input"), _OPT_DICT, where, "input")
    if recorded is not None:
        for i, m in enumerate(_expect(recorded.get("messages"), list, where, "input.messages")):
            _expect(m, dict, where, f"input.messages[{i}]")
            _expect(m.get("role"), str, where, f"input.messages[{i}].role")
        _expect(recorded.get("tools_ref"), _OPT_STR, where, "input.tools_ref")
    # Paths the record names stay inside the episode folder, whether or not the export reads them
    # (the states are not exported, but a folder naming files elsewhere is not exported either).
    for key, what in (("canvas", "Canvas"), ("state", "state file"), ("session", "session file")):
        rel = _expect(d.get(key), _OPT_STR, where, key)
        if rel is not None:
            try:
                folder.path(rel, what, must_exist=False)
            except RecordedDataError as e:
                raise RecordedDataError(f"{where}: {key}: {e}") from None


def open_episode(folder: RecordedFolder) -> EpisodeTrace:
    """The whole trace of an episode to export, every record checked (see the module docstring).

    Raises:
        RecordedDataError: For a refused ``episode.json`` or ``turns.jsonl``: a link out, a line over
            the size limit, more turns than :attr:`ReadLimits.turns`, an unreadable or mistyped line.
    """
    read_header(folder)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TraceWarning)  # an export refuses instead (below)
        trace = EpisodeTrace.open(folder.root, folder.limits)
    if trace.problems:
        raise RecordedDataError(
            f"{folder.name(TURNS_FILE)}: {trace.problems[0]}: refused (an episode is exported only whole)"
        )
    for rec in trace.turns:
        where = f"{folder.name(TURNS_FILE)}: turn {rec.turn}"
        _check_turn(rec.to_dict(), where, folder)
    return trace
