"""Which of our worlds a demonstration file was recorded in.

A file names its scene in its ``data`` attributes (all JSON or text, all data):

* LIBERO writes ``bddl_file_name`` (the task's BDDL file), ``problem_info`` (``problem_name``,
  ``language_instruction``) and ``env_args`` (``{"type": 1, "env_name", "problem_name", "bddl_file",
  "env_kwargs": {...}}``). The BDDL file's suite folder and name (``libero_90/KITCHEN_SCENE3_turn_on_the_stove.bddl``)
  pick the registry task whose BDDL it is; without one, the public datasets' file name
  ``<suite>/<task name>_demo.hdf5`` does. Its scene is built from that BDDL (placements are in the state).
* robosuite's collection format (``DataCollectionWrapper`` + ``gather_demonstrations_as_hdf5``) writes
  ``env`` (the environment class) and ``env_info`` (JSON with ``robots``); robomimic writes ``env_args``
  with ``env_name`` and ``env_kwargs.robots``. The class picks the registry task run by it
  (``robosuite/lift`` for ``Lift``); every demonstration brings its own scene as ``model_file``.

Only the recorded path's last two names are compared: no path from the file is opened.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import Any

from waa.skills.demos.hdf5_checks import json_attr, text_attr
from waa.traces.errors import RecordedDataError

#: The robot our worlds run.
ROBOT = "Panda"


@dataclass(frozen=True)
class WorldMatch:
    """The world a file's demonstrations are replayed in, or why there is none.

    Attributes:
        task: Registry task name (``None``: no world of ours matches).
        family: ``libero`` (the task's own scene) or ``robosuite`` (each demonstration's ``model_file``).
        how: What in the file picked it (``bddl libero_90/...bddl``), or why none matches.
    """

    task: str | None
    family: str
    how: str


def _tasks() -> list[Any]:
    from waa.world import all_tasks

    return all_tasks()


def _bddl_names(data: Any, where: str) -> list[PurePosixPath]:
    args = json_attr(data, "env_args", where) or {}
    kwargs = args.get("env_kwargs") if isinstance(args.get("env_kwargs"), dict) else {}
    try:
        named = [text_attr(data, "bddl_file_name", where, limit=1 << 16)]
    except RecordedDataError:
        named = []
    named += [args.get("bddl_file"), kwargs.get("bddl_file_name")]
    return [PurePosixPath(str(n).replace("\\", "/")) for n in named if isinstance(n, str) and n.endswith(".bddl")]


def _libero(data: Any, path: Path, where: str) -> WorldMatch | None:
    specs = [t for t in _tasks() if "bddl" in t.source]
    by_file = {(Path(t.source["bddl"]).parent.name, Path(t.source["bddl"]).name): t for t in specs}
    names = _bddl_names(data, where)
    for n in names:
        spec = by_file.get((n.parent.name, n.name))
        if spec is not None:
            return WorldMatch(spec.name, "libero", f"BDDL {n.parent.name}/{n.name}")
    for n in names:
        same = [t for t in specs if Path(t.source["bddl"]).name == n.name]
        if len(same) == 1:
            return WorldMatch(same[0].name, "libero", f"BDDL {n.name}")
    stem = path.stem.removesuffix("_demo")
    same = [t for t in specs if t.source.get("name") == stem and t.source.get("benchmark") == path.parent.name]
    if len(same) == 1:
        return WorldMatch(same[0].name, "libero", f"file name {path.parent.name}/{path.name}")
    info = json_attr(data, "problem_info", where)
    if names or (info is not None and info.get("problem_name")):
        named = names[0].as_posix() if names else f"of problem {info.get('problem_name')!r}"
        suites = ", ".join(sorted({str(t.source.get("benchmark")) for t in specs}))
        return WorldMatch(None, "libero", f"LIBERO task {named} is in none of our suites ({suites})")
    return None


def _robots(data: Any, where: str) -> list[str]:
    info = json_attr(data, "env_info", where) or {}
    args = json_attr(data, "env_args", where) or {}
    kwargs = args.get("env_kwargs") if isinstance(args.get("env_kwargs"), dict) else {}
    robots = info.get("robots", kwargs.get("robots", ROBOT))
    return [str(r) for r in (robots if isinstance(robots, list) else [robots])]


def _robosuite(data: Any, where: str) -> WorldMatch | None:
    try:
        env = text_attr(data, "env", where, limit=1 << 12)
    except RecordedDataError:
        env = None
    args = json_attr(data, "env_args", where) or {}
    env = env or (args.get("env_name") if isinstance(args.get("env_name"), str) else None)
    if env is None:
        return None
    specs = [t for t in _tasks() if t.family == "robosuite"]
    spec = next((t for t in specs if t.source.get("env") == env), None)
    if spec is None:
        known = ", ".join(sorted(str(t.source.get("env")) for t in specs))
        return WorldMatch(None, "robosuite", f"environment {env!r} has no world of ours (robosuite: {known})")
    robots = _robots(data, where)
    if robots != [ROBOT]:
        return WorldMatch(None, "robosuite", f"recorded with robot {', '.join(robots)}; our {spec.name} runs a {ROBOT}")
    return WorldMatch(spec.name, "robosuite", f"environment {env} with a {ROBOT}")


def match_world(data: Any, path: Path, where: str) -> WorldMatch:
    """The world for the demonstrations in the ``data`` group of the file ``path`` (see the module docstring)."""
    found = _libero(data, path, where) or _robosuite(data, where)
    if found is not None:
        return found
    return WorldMatch(None, "", "the file names no LIBERO task (bddl_file_name, problem_info) and no robosuite env")
