"""Training log lines and the loss plot."""

import json

from waa.train.progress import LOG_FILE, PLOT_FILE, plot_loss, read_log


def test_plot_from_log(tmp_path):
    """A log with losses gives a PNG; a log without any gives none."""
    rows = [{"step": i, "loss": 3.0 - 0.1 * i} for i in range(1, 6)] + [{"step": 5, "train_runtime": 1.0}]
    (tmp_path / LOG_FILE).write_text("".join(json.dumps(r) + "\n" for r in rows))
    assert read_log(tmp_path) == rows
    path = plot_loss(tmp_path)
    assert path == tmp_path / PLOT_FILE and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    (tmp_path / LOG_FILE).write_text(json.dumps({"step": 1, "train_runtime": 1.0}) + "\n")
    assert plot_loss(tmp_path) is None
