"""Progress of a run: a bar with the running success rate and ETA, and a line per episode."""

from __future__ import annotations

import sys
import time

from tqdm import tqdm

from waa.eval.results import EpisodeRow


def _duration(s: float) -> str:
    return f"{s / 3600:.1f} h" if s >= 5400 else f"{s / 60:.0f} min" if s >= 90 else f"{s:.0f} s"


def episode_line(
    row: EpisodeRow, done: int, total: int, successes: int, finished: int, eta_s: float | None = None
) -> str:
    """``[3/12] OK   robosuite/lift init 17: 6 turns, 5 ops, 24 s   (success 2/3 = 67%, ETA 4 min)``."""
    verdict = "OK  " if row.success else {"finished": "FAIL", "crashed": "CRASH", "timeout": "HUNG"}[row.status]
    reason = "" if row.success else f"  {(row.failure_reason or '')[:100]}"
    rate = successes / finished if finished else 0.0
    return (
        f"[{done}/{total}] {verdict:<5} {row.task} init {row.init_index}: {row.turns} turns, "
        f"{row.physical_ops} ops, {row.wall_s:.0f} s{reason}   (success {successes}/{finished} = {rate:.0%}"
        + (f", ETA {_duration(eta_s)})" if eta_s is not None and done < total else ")")
    )


class Progress:
    """Counts finished episodes of this invocation and shows them.

    Args:
        total: Episodes of the whole run (finished earlier ones included).
        already: Episodes already finished before this invocation.
        bar: Show the tqdm bar (``None``: only when stderr is a terminal).
    """

    def __init__(self, total: int, already: int = 0, bar: bool | None = None) -> None:
        self.total = total
        self.done = already
        self.successes = 0
        self.finished = 0
        self._t0 = time.monotonic()
        self.bar = tqdm(
            total=total,
            initial=already,
            unit="ep",
            dynamic_ncols=True,
            disable=(not sys.stderr.isatty()) if bar is None else not bar,
            file=sys.stderr,
        )

    def update(self, row: EpisodeRow) -> None:
        self.done += 1
        self.finished += 1
        self.successes += int(row.success)
        eta = (time.monotonic() - self._t0) / self.finished * (self.total - self.done)
        line = episode_line(row, self.done, self.total, self.successes, self.finished, eta)
        if self.bar.disable:
            print(line, flush=True)
        else:
            self.bar.write(line)
            self.bar.set_postfix_str(f"success {self.successes}/{self.finished}")
            self.bar.update(1)

    def close(self) -> None:
        self.bar.close()
