"""Bar chart of success per split (PNG, matplotlib's Agg backend: no display needed)."""

from __future__ import annotations

import io
from pathlib import Path

from waa.eval.files import write_atomic
from waa.eval.tables import Rate


def success_chart(rates: dict[str, Rate], path: str | Path, title: str = "Success per split") -> Path:
    """One bar per split (percent), annotated with ``k/n`` (written through :func:`write_atomic`)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(rates)
    values = [rates[n].percent for n in names]
    fig, ax = plt.subplots(figsize=(max(4.0, 0.9 * len(names) + 1.5), 3.6), dpi=120)
    try:
        bars = ax.bar(range(len(names)), values, color="#4a7bb7")
        for bar, n in zip(bars, names, strict=True):
            r = rates[n]
            ax.annotate(
                f"{r.percent:.0f}%\n{r.successes}/{r.episodes}",
                (bar.get_x() + bar.get_width() / 2, bar.get_height()),
                ha="center",
                va="bottom",
                fontsize=8,
            )
        ax.set_xticks(range(len(names)), [n.replace("libero_pro/", "") for n in names], rotation=30, ha="right")
        ax.set_ylim(0, 115)
        ax.set_ylabel("success (%)")
        ax.set_title(title, fontsize=10)
        fig.tight_layout()
        buf = io.BytesIO()
        fig.savefig(buf, format="png")
    finally:
        plt.close(fig)
    return write_atomic(path, buf.getvalue())
