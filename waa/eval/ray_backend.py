"""Ray execution: the same episode processes, scheduled on the nodes of a Ray cluster.

Each Ray task starts the worker process on its node exactly as the local runner does (a fresh
process per episode, the same watchdog), into a scratch folder there; it then returns the
rows and the episode folders packed as ``.tar.gz`` bytes, which the driver unpacks into the
run folder. So nodes need the same ``waa`` install (and LIBERO assets) but no shared disk.
``ray`` is an optional dependency (``pip install 'waa[ray]'``), imported only here.

An archive is data from another machine: it is unpacked with tarfile's ``data`` filter (no
absolute names, nothing leaving the episode folder, no links out, no device files), bounded
in members and bytes, into a fresh folder that replaces the episode's folder only once it is
complete. A refused archive becomes a crashed row naming why; the run goes on.
"""

from __future__ import annotations

import io
import os
import secrets
import shutil
import tarfile
import tempfile
import zlib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from waa.eval.config import EvalConfig
from waa.eval.errors import EvalError
from waa.eval.plan import EpisodeJob
from waa.eval.results import EpisodeRow
from waa.traces.errors import RecordedDataError
from waa.traces.recorded import check_relative


def _import_ray():
    try:
        import ray
    except ImportError:
        raise EvalError(
            "--ray-address needs Ray: install it with `pip install 'waa[ray]'` (or `pip install ray`)"
        ) from None
    return ray


def run_batch_remote(batch: list[dict[str, Any]], config_record: dict[str, Any]) -> list[tuple[dict, bytes]]:
    """Body of the Ray task: run one batch on this node; rows + packed episode folders."""
    import threading

    import waa  # noqa: F401
    from waa.eval.config import EvalConfig
    from waa.eval.launch import run_process

    config = EvalConfig.from_record(config_record)
    jobs = [EpisodeJob(**j) for j in batch]
    scratch = Path(tempfile.mkdtemp(prefix="waa-eval-"))
    try:
        rows = run_process(jobs, config, scratch, threading.Event())
        out = []
        for job, row in zip(jobs, rows, strict=True):
            if row is None:
                continue
            buf = io.BytesIO()
            folder = job.folder(scratch)
            with tarfile.open(fileobj=buf, mode="w:gz") as tar:
                if folder.exists():
                    tar.add(folder, arcname=".")
                log = scratch / "logs" / f"{jobs[0].task.replace('/', '_')}_init_{jobs[0].init_index}.log"
                if log.exists():
                    tar.add(log, arcname="worker.log")
            out.append((row.to_dict(), buf.getvalue()))
        return out
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


#: Bounds on one episode's archive (a long LIBERO episode is ~100 MB of Canvas images and states).
MAX_ARCHIVE_BYTES = 4 << 30
MAX_ARCHIVE_MEMBERS = 100_000


def _check_member(m: tarfile.TarInfo, folder: Path) -> None:
    """Refuse a member our workers never write: an absolute or ``..`` name or link target.

    (The ``data`` filter would strip a leading ``/`` and extract the member inside; a foreign
    archive is refused whole instead.)
    """
    names = [("name", m.name)] + ([("link target", m.linkname)] if m.issym() or m.islnk() else [])
    for what, name in names:
        try:
            check_relative(name, f"member {what}")
        except RecordedDataError as e:
            raise EvalError(f"{folder}: the episode archive was refused: {e}") from None


def _unpack(
    data: bytes, folder: Path, max_bytes: int = MAX_ARCHIVE_BYTES, max_members: int = MAX_ARCHIVE_MEMBERS
) -> None:
    """Unpack an episode archive into ``folder`` (see the module docstring).

    Raises:
        EvalError: ``FOLDER: reason`` for a refused or unreadable archive; ``folder`` is then as it was.
    """
    folder.parent.mkdir(parents=True, exist_ok=True)
    stage = folder.parent / f".{folder.name}.unpack-{os.getpid()}-{secrets.token_hex(4)}"
    stage.mkdir()
    try:
        with tarfile.open(fileobj=io.BytesIO(data), mode="r:gz") as tar:
            members = []
            for m in tar:  # headers only; bounded before anything is written
                _check_member(m, folder)
                members.append(m)
                if len(members) > max_members:
                    raise EvalError(f"{folder}: the episode archive has more than {max_members} members; refused")
            total = sum(m.size for m in members)
            if total > max_bytes:
                raise EvalError(f"{folder}: the episode archive holds {total} bytes, over the limit of {max_bytes}")
            tar.extractall(stage, members=members, filter="data")
    except EvalError:
        shutil.rmtree(stage, ignore_errors=True)
        raise
    except (tarfile.TarError, OSError, EOFError, zlib.error) as e:  # FilterError is a TarError
        shutil.rmtree(stage, ignore_errors=True)
        raise EvalError(f"{folder}: the episode archive was refused: {type(e).__name__}: {e}") from None
    if folder.is_symlink() or folder.is_file():
        folder.unlink()
    elif folder.exists():
        shutil.rmtree(folder)
    os.replace(stage, folder)


class RayBackend:
    """Runs batches as Ray tasks, at most :meth:`slots` in flight."""

    def __init__(self, config: EvalConfig, run_dir: Path) -> None:
        self.config = config
        self.run_dir = run_dir
        self.ray = _import_ray()
        self._inflight: dict[Any, list[EpisodeJob]] = {}
        self._started_here = False

    def describe(self) -> str:
        self._init()
        return f"Ray at {self.config.ray_address}, {self.slots()} episode(s) in flight"

    def slots(self) -> int:
        """Episodes in flight: ``workers`` if set, else what the cluster's CPUs hold."""
        if self.config.workers:
            return self.config.workers
        cpus = self.ray.cluster_resources().get("CPU", 1.0)
        return max(1, int(cpus // self.config.ray_cpus))

    def _init(self) -> None:
        ray = self.ray
        if ray.is_initialized():
            return
        address = None if self.config.ray_address == "local" else self.config.ray_address
        # The workers run the episodes in subprocesses that import waa from this environment.
        env_vars = {k: os.environ[k] for k in ("MUJOCO_GL", "LIBERO_CONFIG_PATH", "WAA_CACHE_DIR") if k in os.environ}
        ray.init(address=address, runtime_env={"env_vars": env_vars}, log_to_driver=False, include_dashboard=False)
        self._started_here = True

    def run(self, batches: list[list[EpisodeJob]]) -> Iterator[EpisodeRow]:
        ray = self.ray
        self._init()
        remote = ray.remote(num_cpus=self.config.ray_cpus, max_retries=0)(run_batch_remote)
        record = self.config.to_record()
        todo = list(batches)
        inflight = self._inflight
        slots = self.slots()
        while todo or inflight:
            while todo and len(inflight) < slots:
                batch = todo.pop(0)
                inflight[remote.remote([j.to_record() for j in batch], record)] = batch
            done, _ = ray.wait(list(inflight), num_returns=1, timeout=1.0)
            for ref in done:
                batch = inflight.pop(ref)
                results = ray.get(ref)
                got = set()
                for row_d, data in results:
                    row = EpisodeRow.from_dict(row_d)
                    job = next(j for j in batch if j.key == row.key)
                    folder = job.folder(self.run_dir)
                    try:
                        _unpack(data, folder)
                    except EvalError as e:  # the episode ran, but its folder cannot be kept
                        row.success, row.status, row.failure_reason = False, "crashed", str(e)
                    row.folder = os.path.relpath(folder, self.run_dir)
                    got.add(row.key)
                    yield row
                missed = [j for j in batch if j.key not in got]
                if missed:
                    todo.insert(0, missed)

    def stop(self) -> None:
        for ref in list(self._inflight):
            try:
                self.ray.cancel(ref, force=True)
            except Exception:  # already finished or gone with its node
                pass
        if self._started_here:
            self.ray.shutdown()
