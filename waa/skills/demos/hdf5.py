"""Demonstration files (HDF5) of LIBERO, robomimic and robosuite as demonstrations.

Layouts read::

    data/                       attrs (LIBERO): problem_info (JSON: problem_name, language_instruction),
                                  bddl_file_name, env_args (JSON: env_name, bddl_file, env_kwargs),
                                  macros_image_convention ("opengl": images stored upside down)
                                attrs (robosuite collection): env (class name), env_info (JSON: robots, ...),
                                  repository_version, date, time
                                attrs (robomimic): env_args (JSON: env_name, env_kwargs.robots)
      demo_0/ (or demo_1 ...)   attrs: model_file (the MuJoCo XML of the scene; robosuite, robomimic, LIBERO)
        actions                 (T, A): the last column is the gripper command (-1 open, +1 close)
        states                  (T, S): flattened MuJoCo states [time, qpos, qvel] (robosuite's collection
                                format has only these two)
        obs/...                 recorded observations, see :mod:`~waa.skills.demos.hdf5_obs`

The public LIBERO datasets keep one file per task in a folder per suite, 50 demonstrations each::

    libero_90/KITCHEN_SCENE3_turn_on_the_stove_demo.hdf5      data/demo_0 ... data/demo_49
    libero_90/LIVING_ROOM_SCENE2_pick_up_the_butter_..._demo.hdf5

A demonstration with ``states`` is **replayed** (unless ``restore`` is off): each state is restored
in our world of the task the file names (:mod:`~waa.skills.demos.replay_match`; a robosuite scene
from its own ``model_file``), which gives what our traces give: TCP pose and finger opening, and the
privileged contacts, object poses, supports, scene-joint positions and held object; then a Canvas
at every segment boundary (:mod:`~waa.skills.demos.boundary_canvas`). Recorded images are kept for
the other frames. Where no world matches, a file with observations is read from them alone (its
``notes`` say why) and one without is refused with the reason. Without states, frames come from
the observations (proprioception, images; nothing privileged).

A file from elsewhere is data: it is opened through :meth:`RecordedFolder.open_hdf5` (external
links and virtual-dataset sources that leave its folder are refused), every dataset and attribute
is checked before it is used (:mod:`~waa.skills.demos.hdf5_checks`), the model XML before MuJoCo
sees it (:mod:`~waa.skills.demos.model_xml`).
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from waa.skills.demos.errors import DemoError
from waa.skills.demos.hdf5_checks import array, json_attr, text_attr
from waa.skills.demos.hdf5_obs import axis_angle_to_quat, image_loader, obs_frames
from waa.skills.demos.quota import TaskQuota
from waa.skills.demos.replay import Replayer, replay_frames, snapshot_at
from waa.skills.demos.replay_match import WorldMatch, match_world
from waa.skills.demos.sim_probe import PRIVILEGED_PURPOSE
from waa.skills.demos.types import Demonstration
from waa.skills.recorded import relative_to
from waa.traces.errors import RecordedDataError
from waa.traces.recorded import RecordedFolder

__all__ = ["axis_angle_to_quat", "hdf5_demos", "read_hdf5"]


def _instruction(data: Any, path: Path) -> str | None:
    for key in ("problem_info", "env_args"):
        info = json_attr(data, key, str(path)) or {}
        kwargs = info.get("env_kwargs") if isinstance(info.get("env_kwargs"), dict) else {}
        text = info.get("language_instruction") or kwargs.get("language_instruction")
        if text:
            return " ".join(str(t) for t in text) if isinstance(text, list) else str(text)
    return None


class _File:
    """What every demonstration of one file shares."""

    def __init__(self, folder: RecordedFolder, rel: str, data: Any, camera: str | None, flip: bool | None) -> None:
        self.folder, self.rel, self.camera = folder, rel, camera
        self.path = Path(folder.name(rel))
        self.match: WorldMatch = match_world(data, self.path, str(self.path))
        self.instruction = _instruction(data, self.path) or self._task_instruction()
        convention = text_attr(data, "macros_image_convention", str(self.path), limit=64)
        self.flip = flip if flip is not None else convention != "opencv"  # robosuite renders upside down

    def _task_instruction(self) -> str:
        """Without one in the file: the matched task's (robosuite's format records none), else the file's name."""
        if self.match.task is not None:
            from waa.world import get_task

            return get_task(self.match.task).instruction
        return self.path.stem.removesuffix("_demo").replace("_", " ")


class _Replay:
    """A demonstration whose states are to be replayed once the file is closed (all its data read)."""

    def __init__(self, f: _File, key: str, group: Any, demo: Demonstration, actions: Any) -> None:
        self.where = f"{f.path}:data/{key}"
        self.match, self.demo, self.actions = f.match, demo, actions
        self.states = array(group["states"], f"{self.where}/states", f.folder.limits)
        if len(self.states) != len(actions):
            raise DemoError(f"{self.where}: states has {len(self.states)} rows but actions has {len(actions)}")
        self.model = text_attr(group, "model_file", self.where) if f.match.family == "robosuite" else None

    def run(self, replayer: Replayer, canvas: bool) -> None:
        """Replace the demonstration's frames with the replay of its states (see the module docstring)."""
        demo, match = self.demo, self.match
        if match.family == "robosuite" and self.model is None:
            demo.notes.append("no model_file: replayed in our own build of the scene (object sizes may differ)")
        probe = replayer.probe(match, self.model, self.where)
        with replayer.timed("replay"):
            frames = replay_frames(probe, self.states, self.actions, self.where)
        for new, old in zip(frames, demo.frames, strict=True):
            new.image = old.image  # the recorded camera image stays the frame's image
        demo.frames, demo.task = frames, match.task
        demo.replay = {"task": str(match.task), "how": match.how}
        demo.privileged_sources = [PRIVILEGED_PURPOSE, f"replay of the recorded states in our {match.task} world"]
        if not probe.world.success():  # the last restored state is the world's now
            demo.notes.append("the benchmark's own check does not hold in the last recorded state")
        if canvas:
            from waa.skills.demos.boundary_canvas import add_canvases

            with replayer.timed("canvas"):
                add_canvases(demo, probe, lambda t: snapshot_at(probe, self.states, self.actions, t))


def _read_demo(f: _File, key: str, group: Any, restore: bool) -> tuple[Demonstration, _Replay | None]:
    import h5py

    where = f"{f.path}:data/{key}"
    has_obs = isinstance(group.get("obs"), h5py.Group)
    has_states = "states" in group
    if "actions" not in group or not (has_obs or has_states):
        raise DemoError(
            f"{where} has no 'actions' with 'obs' or 'states': not a LIBERO, robomimic or robosuite demonstration"
        )
    actions = array(group["actions"], f"{where}/actions", f.folder.limits)
    if len(actions) == 0:
        raise DemoError(f"{where} has no timesteps")
    frames, image_key = obs_frames(group["obs"] if has_obs else None, actions, key, f.camera, where, f.folder.limits)
    demo = Demonstration(
        source="hdf5",
        path=f.path,
        name=f"{f.path.name}#{key}",
        instruction=f.instruction,
        frames=frames,
        task=f.match.task,
        pilot="expert",
        success=True,
        image_loader=image_loader(f.folder, f.rel, key, image_key, f.flip),
    )
    if has_states and restore and f.match.task is not None:
        return demo, _Replay(f, key, group, demo, actions)
    if has_states and not has_obs:
        why = f.match.how if f.match.task is None else "restoring states is off (--no-restore)"
        raise DemoError(f"{where} keeps simulator states but no observations, and cannot be replayed: {why}")
    if has_states and restore:
        demo.notes.append(f"not replayed: {f.match.how}; read from its observations")
    return demo, None


def _demo_number(key: str) -> tuple[int, str]:
    tail = key.split("_", 1)[1]
    return (int(tail), key) if tail.isdigit() else (1 << 30, key)


@contextlib.contextmanager
def _opened(path: Path, folder: RecordedFolder | None) -> Iterator[tuple[RecordedFolder, str, Any, list[str]]]:
    """The file's folder, relative name, ``data`` group and demo keys (in demo-number order), file open."""
    try:
        folder = folder or RecordedFolder(path.parent)
        rel = relative_to(folder, path)
        with folder.open_hdf5(rel, "demonstration file") as h:
            if "data" not in h:
                raise DemoError(f"{path} has no 'data' group: not a LIBERO, robomimic or robosuite demonstration file")
            data = h["data"]
            keys = sorted((k for k in data if k.startswith("demo_")), key=_demo_number)
            if not keys:
                raise DemoError(f"{path}: 'data' holds no demo_* groups")
            yield folder, rel, data, keys
    except RecordedDataError as e:
        raise DemoError(str(e)) from None
    except (OSError, KeyError, ValueError, TypeError, RuntimeError) as e:  # a damaged file fails on reading
        raise DemoError(f"{path}: not a readable demonstration file: {' '.join(str(e).split())}") from None


def hdf5_demos(
    path: str | Path, folder: RecordedFolder | None = None, quota: TaskQuota | None = None
) -> tuple[WorldMatch, list[str]]:
    """The world a file's demonstrations replay in and the demo keys to read (``quota`` applied), nothing replayed.

    Raises:
        DemoError: As :func:`read_hdf5` for a file that cannot be opened or has no demonstrations.
    """
    path = Path(path)
    with _opened(path, folder) as (_, _, data, keys):
        match = match_world(data, path, str(path))
    if quota is not None:
        keys = keys[: quota.take(match.task or str(path), len(keys))]
    return match, keys


def read_hdf5(
    path: str | Path,
    camera: str | None = None,
    flip: bool | None = None,
    folder: RecordedFolder | None = None,
    restore: bool = True,
    quota: TaskQuota | None = None,
    replayer: Replayer | None = None,
    canvas: bool = True,
    demos: Sequence[str] | None = None,
) -> list[Demonstration]:
    """The ``data/demo_*`` of a demonstration file, in demo-number order (see the module docstring).

    Args:
        path: The ``.hdf5`` file.
        camera: Camera to take recorded images from (default: ``agentview``, else the first image dataset).
        flip: Flip recorded images vertically (default: unless ``macros_image_convention`` is ``opencv``).
        folder: The folder the file was given in; its external links and virtual-dataset sources must stay
            inside it (default: the file's own folder).
        restore: Replay recorded simulator states in our world.
        quota: How many demonstrations of each task to take (default: all).
        replayer: The worlds to replay in, shared across files (default: one of this call's own).
        canvas: Compose a replay's Canvas at every segment boundary.
        demos: The demo keys to read (``demo_0``; default: every one, then the quota).

    Raises:
        DemoError: If the file cannot be opened, is refused (a link out, a truncated file, values that are
            not finite, arrays of the wrong shape or over the size limit, a model naming files that are not
            installed assets), cannot be replayed, or does not have one of these layouts.
    """
    path = Path(path)
    own = replayer is None
    replayer = replayer or Replayer()
    with _opened(path, folder) as (folder, rel, data, keys):
        f = _File(folder, rel, data, camera, flip)
        if demos is not None:
            missing = [k for k in demos if k not in keys]
            if missing:
                raise DemoError(f"{path}: no {', '.join(missing)} (it holds {', '.join(keys)})")
            keys = [k for k in keys if k in demos]
        if quota is not None:
            keys = keys[: quota.take(f.match.task or str(path), len(keys))]
        read = [_read_demo(f, k, data[k], restore) for k in keys]
    try:  # every recorded value is read and checked: replay with the file closed
        for _, job in read:
            if job is not None:
                job.run(replayer, canvas)
    finally:
        if own:
            replayer.close()
    return [demo for demo, _ in read]
