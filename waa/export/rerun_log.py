"""``waa export rerun``: one recorded episode -> a Rerun recording (``.rrd``).

Two timelines: ``turn`` (the pilot's decisions) and ``sim_time`` (simulated seconds; it advances
only while the robot executes). Entity paths, all 3-D ones in the robot base frame (z up):

* ``canvas`` — the Canvas the pilot saw each turn;
* ``log/call``, ``log/feedback`` — the tool call and its feedback, as text logs;
* ``world/points`` — the scene point cloud at the start of each turn. The trace keeps no point
  cloud, so it is recomputed: the recorded simulator state is restored in a freshly built world
  and the scene is captured from the agent view and a ring of virtual cameras (``--no-sim``
  skips this and everything else that needs the simulator);
* ``world/tcp`` — the tool frame at the start of each turn (x red, y green, z blue), and
  ``world/tcp_path`` the path it took: through the control-rate samples when the episode was
  recorded with ``--record-steps``, else through the turn starts;
* ``world/ghost`` — the target pose of the turn's proposal (the ghost the pilot was shown
  next), from the feedback of a proposal tool (``position`` + ``quaternion_xyzw``);
* with ``--record-steps`` data, on ``sim_time``: ``cameras/<camera>`` the camera streams,
  ``joints/joint_<i>`` and ``joints/joint_<i>_target`` the joint angles and commanded targets,
  ``gripper/opening`` and ``gripper/command``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

from waa.export.errors import ExportError
from waa.traces.reader import EpisodeTrace
from waa.traces.records import TurnRecord
from waa.traces.steps import StepStream, has_steps, read_steps

AXIS_COLORS = [(230, 60, 60), (60, 200, 60), (60, 90, 230)]


@dataclass(frozen=True)
class RerunExportConfig:
    """What ``waa export rerun`` makes.

    Attributes:
        run: The episode folder.
        out: The ``.rrd`` file.
        sim: Rebuild the scene to recompute point clouds and the turn-start TCP poses.
        point_size: Edge (px) of the cameras fused into each point cloud.
        voxel: Voxel size (m) the point clouds are thinned to.
    """

    run: str
    out: str
    sim: bool = True
    point_size: int = 128
    voxel: float = 0.01


@dataclass
class RerunExportSummary:
    """What was written: the file, its turns and samples, the entity paths logged, its size."""

    out: Path
    turns: int
    samples: int
    entities: list[str] = field(default_factory=list)
    bytes: int = 0


def _rerun() -> Any:
    try:
        import rerun as rr
    except ImportError as e:
        raise ExportError(
            f"{e}; the export formats are an optional extra: .venv/bin/pip install -c requirements.lock -e '.[export]'"
        ) from None
    return rr


class _Log:
    """A recording stream that remembers the entity paths it logged."""

    def __init__(self, rr: Any, out: Path, name: str) -> None:
        self.rr = rr
        self.rec = rr.RecordingStream("waa", recording_id=name)
        self.rec.save(str(out))
        self.entities: set[str] = set()

    def __call__(self, path: str, *items: Any, static: bool = False) -> None:
        self.rec.log(path, *items, static=static)
        self.entities.add(path)

    def time(self, turn: int | None = None, sim_time: float | None = None) -> None:
        if turn is not None:
            self.rec.set_time("turn", sequence=int(turn))
        if sim_time is not None:
            self.rec.set_time("sim_time", duration=float(sim_time))

    def close(self) -> None:
        self.rec.flush()
        self.rec.disconnect()


def export_rerun(cfg: RerunExportConfig) -> RerunExportSummary:
    """Write the recording (see the module docstring).

    Raises:
        ExportError: The export extra is missing.
        RecordedDataError: A recorded file refused on reading (``FILE: reason``).
    """
    rr = _rerun()
    trace = EpisodeTrace.open(cfg.run)
    steps = read_steps(trace.files) if has_steps(trace.files) else None
    out = Path(cfg.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    log = _Log(rr, out, f"{trace.episode.get('task', 'episode')}/init_{trace.episode.get('init_index', 0)}")
    world = _world(trace) if cfg.sim else None
    try:
        log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        log("episode", rr.TextDocument(_describe(trace), media_type="text/markdown"), static=True)
        tcp_path: list[NDArray[np.float64]] = []
        for turn in trace.turns:
            _turn(log, trace, turn, world, cfg, tcp_path, steps)
        if steps is not None:
            _steps(log, steps)
    finally:
        log.close()
        if world is not None:
            world.close()
    entities = sorted(log.entities)
    return RerunExportSummary(out, len(trace.turns), len(steps) if steps else 0, entities, out.stat().st_size)


def _world(trace: EpisodeTrace) -> Any:
    from waa.world import make_world

    return make_world(str(trace.episode.get("task", "")), int(trace.episode.get("init_index", 0) or 0))


def _describe(trace: EpisodeTrace) -> str:
    e = trace.episode
    verdict = {True: "success", False: "failure", None: "unknown"}[trace.success]
    return (
        f"# {e.get('task', '?')} (init {e.get('init_index', '?')})\n\n{e.get('instruction', '')}\n\n"
        f"pilot: {json.dumps(e.get('pilot', {}).get('name'))}, {len(trace.turns)} turns, {verdict}"
    )


def _turn(
    log: _Log,
    trace: EpisodeTrace,
    turn: TurnRecord,
    world: Any,
    cfg: RerunExportConfig,
    tcp_path: list[NDArray[np.float64]],
    steps: StepStream | None,
) -> None:
    rr = log.rr
    state = trace.load_state(turn)
    sim_time = float(np.asarray(state["mujoco"]).reshape(-1)[0]) if state and "mujoco" in state else None
    log.time(turn=turn.turn, sim_time=sim_time)
    if turn.canvas:
        data = trace.files.image_bytes(turn.canvas, f"Canvas of turn {turn.turn}")
        log("canvas", rr.EncodedImage(contents=data, media_type="image/png"))
    call, fb = turn.call, turn.feedback
    log("log/call", rr.TextLog(f"{call.get('name')} {json.dumps(call.get('arguments'))}", level="INFO"))
    log("log/feedback", rr.TextLog(str(fb.get("message", "")), level="INFO" if fb.get("ok") else "WARN"))
    if world is not None and state is not None:
        world.set_state(state)
        robot = world.robot_state()
        tcp_path.append(np.asarray(robot.tcp_position))
        log("world/tcp", _axes(rr, robot.tcp_position, robot.tcp_quat_xyzw, 0.06))
        cloud = world.scene_point_cloud(size=cfg.point_size, voxel=cfg.voxel)
        log("world/points", rr.Points3D(cloud.points, colors=cloud.colors, radii=cfg.voxel / 2))
    path = _path_until(steps, turn.turn) if steps is not None else np.asarray(tcp_path)
    if len(path) >= 2:
        log("world/tcp_path", rr.LineStrips3D([path], colors=[(250, 200, 40)]))
    ghost = _ghost_pose((fb.get("data") or {}) if isinstance(fb.get("data"), dict) else {})
    if ghost is not None:
        log("world/ghost", _axes(rr, *ghost, 0.08))


def _axes(rr: Any, position: Any, quat_xyzw: Any, length: float) -> Any:
    """A tool frame as three arrows (x red, y green, z blue)."""
    R = Rotation.from_quat(np.asarray(quat_xyzw, dtype=np.float64)).as_matrix()
    origin = np.asarray(position, dtype=np.float64)
    return rr.Arrows3D(origins=[origin] * 3, vectors=(R.T * length), colors=AXIS_COLORS)


def _ghost_pose(data: dict[str, Any]) -> tuple[NDArray[np.float64], NDArray[np.float64]] | None:
    """The proposal's target pose, if the feedback names one (finite position and unit quaternion)."""
    p, q = data.get("position"), data.get("quaternion_xyzw")
    if not data.get("action_id") or p is None or q is None:
        return None
    try:
        pos, quat = np.asarray(p, dtype=np.float64), np.asarray(q, dtype=np.float64)
    except (TypeError, ValueError):
        return None
    if pos.shape != (3,) or quat.shape != (4,) or not np.all(np.isfinite([*pos, *quat])) or np.linalg.norm(quat) < 1e-6:
        return None
    return pos, quat / np.linalg.norm(quat)


def _path_until(steps: StepStream, turn: int) -> NDArray[np.float64]:
    """The TCP positions of the samples recorded before ``turn`` started."""
    return steps.arrays["tcp_position"][steps.arrays["turn"] < turn]


def _steps(log: _Log, steps: StepStream) -> None:
    """The control-rate stream on the ``sim_time`` timeline (and each sample's turn)."""
    rr = log.rr
    a = steps.arrays
    times = [rr.TimeColumn("sim_time", duration=a["t"]), rr.TimeColumn("turn", sequence=a["turn"])]
    for i in range(a["joint_positions"].shape[1]):
        for path, values in ((f"joints/joint_{i + 1}", a["joint_positions"][:, i]),
                             (f"joints/joint_{i + 1}_target", a["joint_target"][:, i])):  # fmt: skip
            log.rec.send_columns(path, indexes=times, columns=rr.Scalars.columns(scalars=values))
            log.entities.add(path)
    gripper = {"gripper/opening": a["gripper_opening"], "gripper/command": np.where(a["gripper_closed"], 1.0, -1.0)}
    for path, values in gripper.items():
        log.rec.send_columns(path, indexes=times, columns=rr.Scalars.columns(scalars=values))
        log.entities.add(path)
    for cam in steps.header.cameras:
        for t, turn, data in zip(a["t"], a["turn"], steps.jpegs(cam), strict=True):
            log.time(turn=int(turn), sim_time=float(t))
            log(f"cameras/{cam}", rr.EncodedImage(contents=data, media_type="image/jpeg"))
