"""`waa run --pilot openai --model M --base-url U`: the flags reach a real episode over HTTP."""

from __future__ import annotations

import json
import subprocess
import sys

from tests.agents.openai_server import FakeOpenAI, completion
from waa.agents.cli_options import model_setup
from waa.cli import build_parser
from waa.traces import EpisodeTrace


def test_waa_run_openai_pilot_end_to_end(tmp_path):
    """A model that ends the episode at once: trace names the model/endpoint, the run fails honestly."""
    answer = completion("OBSERVED: a cube.\nINTENT: stop.", [("finish_task", json.dumps({"success": False}))], 321, 9)
    with FakeOpenAI(lambda req: answer) as srv:
        proc = subprocess.run(
            [sys.executable, "-m", "waa.cli", "run", "robosuite/lift", "--pilot", "openai", "--model", "tiny-vlm"]
            + ["--base-url", srv.base_url, "--imagination-model", "tiny-imagine", "--out", str(tmp_path)],
            capture_output=True,
            text=True,
            timeout=300,
        )
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "FAILURE" in proc.stdout and "ended by finish_task" in proc.stdout
    trace = EpisodeTrace.open(tmp_path)
    pilot = trace.episode["pilot"]
    assert pilot["name"] == "openai" and pilot["model"] == "tiny-vlm" and pilot["base_url"] == srv.base_url
    assert pilot["imagination"]["model"] == "tiny-imagine" and "api_key" not in pilot
    assert len(trace) == 1 and trace[0].usage["input_tokens"] == 321
    assert srv.requests[0]["model"] == "tiny-vlm"


def test_model_setup_builds_vlm_grounding_and_no_pilot_options_for_scripted():
    """--grounding vlm gets its own model config in the run's profile; a scripted pilot gets no options."""
    args = build_parser().parse_args(
        ["run", "robosuite/lift", "--grounding", "vlm", "--model", "m", "--base-url", "http://127.0.0.1:9/v1"]
        + ["--profile", "norm_yx_1000", "--grounding-model", "pointer"]
    )
    setup = model_setup(args)
    assert setup.pilot_options == {} and setup.imagination is None
    assert setup.grounding_config.model.model == "pointer" and setup.grounding_config.profile == "norm_yx_1000"
