"""What a learning run learns from: demonstrations read (replayed) and paired, before any model is asked.

``waa skills learn --demos`` takes episode folders, demonstration files and folders of either, for
one a folder of LIBERO-90 demonstration files as the public datasets lay them out::

    libero_90/
      KITCHEN_SCENE3_turn_on_the_stove_demo.hdf5     data/demo_0 ... demo_49: actions, states, obs/...
      KITCHEN_SCENE10_close_the_top_drawer_of_the_cabinet_demo.hdf5
      ...                                            data.attrs: problem_info, bddl_file_name, env_args

Like the paper (one expert trajectory per LIBERO-90 task), it takes ``per_task`` demonstrations of
each task from the files (the first by demo number; default 1), each replayed in our world of its
task (:mod:`waa.skills.demos.hdf5`). Episode folders are all taken: a failed attempt and the human
correction branched from it become one teaching pair. A file or folder that cannot be read is
reported and skipped; the others are still learned from. :func:`dry_run_lines` says what would be
learned (task, file, demo, the events found) without a model or a library.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from waa.skills.demos import DemoError, Demonstration, Replayer, TaskQuota, find_demonstrations, read_demonstrations
from waa.skills.evolution.teaching import branch_turn

#: Demonstrations of each task a learning run takes from demonstration files by default (the paper's one).
DEFAULT_PER_TASK = 1


@dataclass
class LearnInput:
    """The demonstrations of a run and what could not be read.

    Attributes:
        demos: Every demonstration read, in path order.
        failed: ``(path, reason)`` of each file or folder skipped.
    """

    demos: list[Demonstration] = field(default_factory=list)
    failed: list[tuple[str, str]] = field(default_factory=list)


def read_inputs(
    demo_paths: list[str | Path], restore: bool = True, per_task: int = DEFAULT_PER_TASK, canvas: bool = True
) -> LearnInput:
    """Read every demonstration under ``demo_paths`` (``per_task`` of each task from files), one file at a time."""
    out = LearnInput()
    quota = TaskQuota(per_task)
    with Replayer() as replayer:
        for p in demo_paths:
            try:
                found = find_demonstrations(p)
            except DemoError as e:
                out.failed.append((str(p), str(e)))
                continue
            for f in found:
                try:
                    out.demos += read_demonstrations(f, restore, quota=quota, replayer=replayer, canvas=canvas)
                except DemoError as e:
                    out.failed.append((str(f), str(e)))
    return out


def plan(demos: list[Demonstration]) -> list[tuple[str, Demonstration, tuple[Demonstration, int] | None]]:
    """(kind, demonstration, teaching attempt) in order; attempts used by a teaching pair are not repeated."""
    pairs = {id(d): branch_turn(d, demos) for d in demos}
    used = {id(p[0]) for p in pairs.values() if p}
    out = []
    for d in demos:
        if pairs[id(d)]:
            out.append(("teaching", d, pairs[id(d)]))
        elif id(d) not in used:
            out.append(("demonstration", d, None))
    return out


def dry_run_lines(inputs: LearnInput) -> list[str]:
    """What a learning run would learn from: a line per demonstration (task, file, demo) and per event found."""
    from waa.skills.segment import detect_events, segment

    entries = plan(inputs.demos)
    n = len(entries) + len(inputs.failed)
    lines = [f"[{i}/{n}] {p}: skipped: {why}" for i, (p, why) in enumerate(inputs.failed, start=1)]
    for i, (kind, demo, _) in enumerate(entries, start=len(inputs.failed) + 1):
        key = demo.name.partition("#")[2]
        where = f"{demo.path} {key}" if key else str(demo.path)
        replay = f"; replayed in our {demo.replay['task']} world" if demo.replay else ""
        lines.append(
            f"[{i}/{n}] {demo.task or '(no task)'}  {where} ({kind}): {len(demo.frames)} frames, "
            f"{len(segment(demo))} segments{replay}"
        )
        lines += [f"    note: {note}" for note in demo.notes]
        for e in detect_events(demo):
            flag = " [privileged]" if e.privileged else ""
            objects = ", ".join(e.objects) or "-"
            lines.append(f"    frame {e.frame}->{e.after}  {e.kind:<19} {objects}: {e.detail}{flag}")
    tasks = {d.task or d.name for _, d, _ in entries}
    lines.append(
        f"dry run: {len(entries)} demonstrations of {len(tasks)} tasks would be learned from, "
        f"{len(inputs.failed)} skipped (no model asked, no library touched)"
    )
    return lines
