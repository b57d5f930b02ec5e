"""What a learning run learns from: demonstrations listed and paired before a model is asked, files read in turn.

``waa skills learn --demos`` takes episode folders, demonstration files and folders of either, for
one a folder of LIBERO-90 demonstration files as the public datasets lay them out::

    libero_90/
      KITCHEN_SCENE3_turn_on_the_stove_demo.hdf5     data/demo_0 ... demo_49: actions, states, obs/...
      KITCHEN_SCENE10_close_the_top_drawer_of_the_cabinet_demo.hdf5
      ...                                            data.attrs: problem_info, bddl_file_name, env_args

Like the paper (one expert trajectory per LIBERO-90 task), it takes ``per_task`` demonstrations of
each task from the files (the first by demo number; default 1), each replayed in our world of its
task (:mod:`waa.skills.demos.hdf5`) when its turn comes. Episode folders are all taken, and read
first: a failed attempt and the human
correction branched from it become one teaching pair. A file or folder that cannot be read is
reported and skipped; the others are still learned from. :func:`dry_run_lines` says what would be
learned (task, file, demo, the events found) without a model or a library.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from waa.skills.demos import (
    DemoError,
    Demonstration,
    DemoSource,
    Replayer,
    TaskQuota,
    list_demonstrations,
)
from waa.skills.evolution.teaching import branch_turn

#: Demonstrations of each task a learning run takes from demonstration files by default (the paper's one).
DEFAULT_PER_TASK = 1


@dataclass
class Entry:
    """One thing to learn from, in order.

    Attributes:
        kind: ``demonstration`` or ``teaching`` (a correction, with the attempt it was branched from).
        source: Where it is read from.
        demo: The demonstration, once read (episode folders are read up front to find teaching pairs;
            a file's demonstration when :meth:`LearnInput.load` reads it).
        pair: For teaching: the failed attempt and the turn the correction branched from.
    """

    kind: str
    source: DemoSource
    demo: Demonstration | None = None
    pair: tuple[Demonstration, int] | None = None

    @property
    def name(self) -> str:
        return self.demo.name if self.demo is not None else self.source.name


@dataclass
class LearnInput:
    """What a run learns from: the entries in order, what could not be read, and the worlds replays run in.

    A file's demonstration is read (replayed, its boundary Canvases composed) only when :meth:`load` is
    called, one at a time, and let go with :meth:`release`: a LIBERO-90 folder is ninety replays.

    Attributes:
        entries: Every entry, in path order (attempts used by a teaching pair are not repeated).
        failed: ``(path, reason)`` of each file or folder skipped.
    """

    restore: bool = True
    canvas: bool = True
    entries: list[Entry] = field(default_factory=list)
    failed: list[tuple[str, str]] = field(default_factory=list)
    replayer: Replayer = field(default_factory=Replayer)

    def load(self, entry: Entry) -> Demonstration:
        """The entry's demonstration (read now for a file's one).

        Raises:
            DemoError: If it cannot be read or is refused.
        """
        if entry.demo is None:
            entry.demo = entry.source.read(self.restore, self.canvas, self.replayer)
        return entry.demo

    def release(self, entry: Entry) -> None:
        """Let a file's demonstration go (its Canvases are the bulk of it); episode folders stay."""
        if entry.source.key is not None:
            entry.demo = None

    def close(self) -> None:
        self.replayer.close()

    def __enter__(self) -> LearnInput:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def read_inputs(
    demo_paths: list[str | Path], restore: bool = True, per_task: int = DEFAULT_PER_TASK, canvas: bool = True
) -> LearnInput:
    """List everything under ``demo_paths`` (``per_task`` of each task from files) and read the episode folders."""
    out = LearnInput(restore=restore, canvas=canvas)
    quota = TaskQuota(per_task)
    found: list[tuple[DemoSource, Demonstration | None]] = []
    for p in demo_paths:
        try:
            sources = list_demonstrations(p, quota=quota)
        except DemoError as e:
            out.failed.append((str(p), str(e)))
            continue
        for src in sources:
            if src.key is not None:
                found.append((src, None))
                continue
            try:
                found.append((src, src.read(restore)))
            except DemoError as e:
                out.failed.append((str(src.path), str(e)))
    traces = [d for _, d in found if d is not None]
    pairs = {id(d): branch_turn(d, traces) for d in traces}
    used = {id(pr[0]) for pr in pairs.values() if pr}
    for src, demo in found:
        if demo is not None and pairs[id(demo)]:
            out.entries.append(Entry("teaching", src, demo, pairs[id(demo)]))
        elif demo is None or id(demo) not in used:
            out.entries.append(Entry("demonstration", src, demo))
    return out


def dry_run_lines(inputs: LearnInput) -> list[str]:
    """What a learning run would learn from: a line per demonstration (task, file, demo) and per event found.

    Each file's demonstration is read (replayed) in turn and let go.
    """
    from waa.skills.segment import detect_events, segment

    n = len(inputs.entries) + len(inputs.failed)
    lines = [f"[{i}/{n}] {p}: skipped: {why}" for i, (p, why) in enumerate(inputs.failed, start=1)]
    learned, tasks = 0, set()
    for i, entry in enumerate(inputs.entries, start=len(inputs.failed) + 1):
        try:
            demo = inputs.load(entry)
        except DemoError as e:
            lines.append(f"[{i}/{n}] {entry.name}: skipped: {e}")
            continue
        where = f"{demo.path} {entry.source.key}" if entry.source.key else str(demo.path)
        replay = f"; replayed in our {demo.replay['task']} world" if demo.replay else ""
        lines.append(
            f"[{i}/{n}] {demo.task or '(no task)'}  {where} ({entry.kind}): {len(demo.frames)} frames, "
            f"{len(segment(demo))} segments{replay}"
        )
        lines += [f"    note: {note}" for note in demo.notes]
        for e in detect_events(demo):
            flag = " [privileged]" if e.privileged else ""
            objects = ", ".join(e.objects) or "-"
            lines.append(f"    frame {e.frame}->{e.after}  {e.kind:<19} {objects}: {e.detail}{flag}")
        learned += 1
        tasks.add(demo.task or demo.name)
        inputs.release(entry)
    lines.append(
        f"dry run: {learned} demonstrations of {len(tasks)} tasks would be learned from, "
        f"{n - learned} skipped (no model asked, no library touched)"
    )
    return lines
