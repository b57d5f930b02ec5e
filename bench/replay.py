"""Replay + segmentation time per demonstration: HDF5 simulator states restored in our world and segmented.

Per demonstration: the restore-and-probe of every recorded state (TCP pose, finger opening,
privileged contacts, object poses, supports, scene joints), the segmentation of the frames, and
the Canvas at every segment boundary; the world build (once per task, or per robosuite scene)
is counted apart. Without ``--demos`` the bench writes its own files first: robosuite's Lift with a
scripted lift recorded by robosuite's ``DataCollectionWrapper`` and gathered by its
``gather_demonstrations_as_hdf5``, and our scripted expert's "turn on the stove" (LIBERO-90) in the
LIBERO dataset layout (``tests/skills/demo_files.py`` writes both).

Run: ``.venv/bin/python bench/replay.py [--demos FILE|FOLDER ...] [--per-task N] [--no-canvas] [--smoke]``
(``--smoke``: only the robosuite file, no Canvas).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path


def _own_files(out: Path, smoke: bool) -> list[Path]:
    from tests.skills.demo_files import libero_run_file, robosuite_collection_file

    t0 = time.perf_counter()
    files = [robosuite_collection_file(out / "robosuite")]
    if not smoke:
        files.append(libero_run_file(out / "libero"))
    print(f"wrote {len(files)} demonstration files in {time.perf_counter() - t0:.1f} s")
    return files


def main() -> None:
    from waa.skills.demos import ALL, Replayer, TaskQuota, find_demonstrations, read_demonstrations
    from waa.skills.segment import segment

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--demos", nargs="*", help="demonstration files or folders (default: write two, see above)")
    p.add_argument("--per-task", type=int, default=ALL, help="demonstrations of each task (default: all)")
    p.add_argument("--no-canvas", action="store_true", help="no Canvas at the segment boundaries")
    p.add_argument("--out", help="where the bench's own files go (default: a temporary folder)")
    p.add_argument("--smoke", action="store_true", help="the robosuite file only, no Canvas")
    a = p.parse_args()
    canvas = not (a.no_canvas or a.smoke)
    with tempfile.TemporaryDirectory() as tmp:
        files = [Path(d) for d in a.demos] if a.demos else _own_files(Path(a.out or tmp), a.smoke)
        quota = TaskQuota(a.per_task)
        rows = []
        with Replayer() as replayer:
            for f in [x for d in files for x in find_demonstrations(d)]:
                before = dict(replayer.seconds)
                t0 = time.perf_counter()
                demos = read_demonstrations(f, quota=quota, replayer=replayer, canvas=canvas)
                read_s = time.perf_counter() - t0
                spent = {k: v - before[k] for k, v in replayer.seconds.items()}
                for d in demos:
                    t1 = time.perf_counter()
                    segs = segment(d)
                    seg_s = time.perf_counter() - t1
                    # the file's other reads (datasets, checks) go with the replay, shared out over its demos
                    replay_s = (read_s - spent["build"] - spent["canvas"]) / len(demos)
                    rows.append((d, len(segs), replay_s, seg_s, spent["canvas"] / len(demos), spent["build"]))
                    print(
                        f"{d.name:<60} {d.task or '-':<16} {len(d.frames):5d} frames {len(segs):3d} segments  "
                        f"replay {replay_s:6.2f} s  segment {seg_s * 1000:6.1f} ms  "
                        f"canvas {spent['canvas'] / len(demos):6.2f} s ({len(d.canvases)})  "
                        f"world build {spent['build']:5.2f} s"
                    )
    per_demo = [r[2] + r[3] for r in rows]
    per_frame = [(r[2] + r[3]) / len(r[0].frames) * 1000 for r in rows]
    builds = [r[5] for r in rows if r[5] > 0]
    canvases = [r[4] for r in rows]
    print(
        f"boundary Canvas: median {statistics.median(canvases):.2f} s per demonstration; "
        f"world build: median {statistics.median(builds) if builds else 0.0:.2f} s per task"
    )
    print(
        f"replay + segmentation per demonstration: median {statistics.median(per_demo):.2f} s over {len(rows)} "
        f"({statistics.median(per_frame):.2f} ms per frame)"
    )


if __name__ == "__main__":
    main()
