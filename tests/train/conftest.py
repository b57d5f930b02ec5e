"""Fixtures of the training tests: one real scripted lift episode, a tiny model, their export."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")
pytest.importorskip("trl", reason="the [train] extra is not installed")


def run_waa(*args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    """The real `waa` command in a child process."""
    return subprocess.run(
        [sys.executable, "-m", "waa.cli", *args], capture_output=True, text=True, timeout=timeout, check=False
    )


@pytest.fixture(scope="session")
def lift_run(tmp_path_factory) -> Path:
    """A successful scripted robosuite/lift episode (real simulator, real trace)."""
    out = tmp_path_factory.mktemp("lift") / "run"
    r = run_waa("run", "robosuite/lift", "--out", str(out))
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    return out


@pytest.fixture(scope="session")
def tiny_model(tmp_path_factory) -> Path:
    """A tiny random Qwen2.5-VL folder."""
    from waa.train.tiny import build_tiny_model

    return build_tiny_model(tmp_path_factory.mktemp("tiny") / "qwen2_5_vl")


@pytest.fixture(scope="session")
def dataset(lift_run, tiny_model, tmp_path_factory) -> Path:
    """The export of the lift episode, token lengths counted with the tiny model's processor."""
    from waa.train.export import ExportConfig, export

    out = tmp_path_factory.mktemp("dataset") / "ds"
    export(ExportConfig(runs=[str(lift_run)], out=str(out), processor=str(tiny_model)))
    return out


class _TeacherClient:
    """Stands in for the ``openai`` SDK client: each completion is the scripted expert's decision for the view the
    pilot is answering, written as a model writes it: OBSERVED / INTENT lines (with a marker per turn) and a call."""

    def __init__(self, teacher) -> None:
        self.teacher = teacher
        self.chat = self
        self.completions = self

    def create(self, **kw):
        import json
        from types import SimpleNamespace

        view = self.teacher.view
        action = self.teacher.scripted.act(view)
        text = (
            f"OBSERVED: the teacher sees observation-marker-{view.turn:02d} in every view\n"
            f"INTENT: the teacher intends intent-marker-{view.turn:02d} with this call\n"
            f"<tool_call>\n{json.dumps({'name': action.name, 'arguments': action.arguments})}\n</tool_call>"
        )
        message = SimpleNamespace(content=text, tool_calls=None)
        return SimpleNamespace(choices=[SimpleNamespace(message=message, finish_reason="stop")], usage=None)


def _teacher_pilot():
    """The `openai` pilot over :class:`_TeacherClient` (registered as ``sft_teacher`` so an episode can name it)."""
    from waa.agents.main_agent import OpenAIPilot
    from waa.agents.pilot import make_pilot, register_pilot
    from waa.models.client import ChatBackend
    from waa.models.config import ModelConfig

    @register_pilot("sft_teacher")
    class Teacher(OpenAIPilot):
        def __init__(self) -> None:
            config = ModelConfig(model="teacher", base_url="http://127.0.0.1:9/v1")
            super().__init__(config=config, backend=ChatBackend(config, client=_TeacherClient(self)))
            self.scripted = make_pilot("scripted")
            self.view = None

        def reset(self, instruction: str) -> None:
            super().reset(instruction)
            self.scripted.reset(instruction)

        def act(self, view):
            self.view = view
            return super().act(view)

    return Teacher()


@pytest.fixture(scope="session")
def teacher_run(tmp_path_factory) -> Path:
    """A successful lift episode piloted through the real `openai` pilot (its requests recorded as sent), with the
    scripted expert behind a stand-in endpoint: each request repeats the teacher's previous INTENT line."""
    from waa.episode.loop import run_task

    out = tmp_path_factory.mktemp("teacher") / "run"
    result = run_task("robosuite/lift", 0, _teacher_pilot(), out)
    assert result.success, result.failure_reason
    return out
