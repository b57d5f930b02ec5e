"""Per-role endpoints over real HTTP: the paper's student setting, where only the main agent is the student.

Two local servers: the student serves the main agent; the teacher serves the Imagination Agent, the
Skill Agent (both stages) and VLM grounding. Each server must see only its roles' requests, under
its own model name and key, and the trace must say which endpoint every call went to.
"""

from __future__ import annotations

import json

from tests.agents.openai_server import FakeOpenAI, completion
from tests.skills.demo_files import CLOSE_AT, libero_file
from tests.skills.evolution.scripted import ACCEPT, Script, candidate, proposal
from tests.skills.evolution.scripted import role_of as role_by_prompt
from waa.agents.skill_agent import EVIDENCE, GUIDANCE
from waa.cli import main
from waa.skills.history import versions
from waa.traces import EpisodeTrace

FRAMES = [CLOSE_AT - 1, CLOSE_AT]

STUDENT, TEACHER = "student-pilot", "teacher-vlm"
STUDENT_KEY, TEACHER_KEY = "sk-student-7f1c", "sk-teacher-93ad"
MAIN_STEPS = [
    ("imagine_action", {"instruction": "check the clearance above the cube"}),
    ("consult_mmskill", {"skill_id": "pick_place", "question": "is the gripper open wide enough?"}),
    ("locate_point", {"query": "red cube"}),
    ("finish_task", {"success": False}),
]


def role_of(req: dict) -> str:
    """Which role sent ``req``, from the functions it offers (each role has its own set)."""
    names = {t["function"]["name"] for t in req.get("tools", [])}
    if "execute_action" in names:
        return "main"
    if "finish_imagination" in names:
        return "imagination"
    if names == {EVIDENCE}:
        return "skill_evidence"
    if names == {GUIDANCE}:
        return "skill_guidance"
    if "point_at" in names or "box_around" in names:
        return "grounding"
    raise AssertionError(f"a request no role sends: {sorted(names)}")


class Student:
    """The main agent's model: one step of MAIN_STEPS per request; refuses anything else."""

    def __call__(self, req: dict):
        assert role_of(req) == "main" and req["model"] == STUDENT
        self.n = getattr(self, "n", 0) + 1
        return completion("OBSERVED: x\nINTENT: y", [MAIN_STEPS[min(self.n, len(MAIN_STEPS)) - 1]])


def teacher(req: dict):
    """The sub-agents' model: answers each role with its one valid call; refuses the main agent's requests."""
    role = role_of(req)
    assert role != "main" and req["model"] == TEACHER
    if role == "imagination":
        return completion("", [("finish_imagination", {"status": "ready"})])
    if role == "skill_evidence":
        return completion("", [(EVIDENCE, {"state_ids": ["grasped"], "reference_ids": [], "reason": "text only"})])
    if role == "skill_guidance":
        args = {"applicability": "uncertain", "reference_differences": [], "uncertainty": ["depth hidden"]}
        return completion("", [(GUIDANCE, args)])
    return completion("", [("not_visible", {"reason": "a test server sees nothing"})])


def test_only_the_main_agent_talks_to_the_student(skill_library, tmp_path, monkeypatch):
    """`waa run` with --base-url STUDENT and --imagination/--skill/--grounding-base-url TEACHER: each server gets
    only its roles' requests with its own model and key; every model call in the trace names its endpoint."""
    monkeypatch.setenv("STUDENT_KEY", STUDENT_KEY)
    monkeypatch.setenv("TEACHER_KEY", TEACHER_KEY)
    for var in ("WAA_API_KEY", "WAA_MODEL", "WAA_BASE_URL"):
        monkeypatch.delenv(var, raising=False)
    out = tmp_path / "ep"
    with FakeOpenAI(Student()) as student, FakeOpenAI(teacher) as teach:
        argv = ["run", "robosuite/lift", "--pilot", "openai", "--out", str(out), "--max-turns", "6"]
        argv += ["--model", STUDENT, "--base-url", student.base_url, "--api-key-env", "STUDENT_KEY"]
        argv += ["--skills", str(skill_library), "--grounding", "vlm"]
        for role in ("imagination", "skill", "grounding"):
            argv += [f"--{role}-model", TEACHER, f"--{role}-base-url", teach.base_url]
            argv += [f"--{role}-api-key-env", "TEACHER_KEY"]
        assert main(argv) == 1  # the pilot ended it with finish_task(false): a failed episode, no crash
    assert student.errors == [] and teach.errors == []

    assert [role_of(r) for r in student.requests] == ["main"] * 4
    assert [role_of(r) for r in teach.requests] == ["imagination", "skill_evidence", "skill_guidance", "grounding"]
    assert set(student.keys) == {STUDENT_KEY} and set(teach.keys) == {TEACHER_KEY}

    trace = EpisodeTrace.open(out)
    calls = [c for t in trace for c in t.model_calls]
    where = [(c["role"], c["model"], c["base_url"]) for c in calls]
    s, t = student.base_url, teach.base_url
    assert where == [
        ("main", STUDENT, s),
        ("imagination", TEACHER, t),
        ("main", STUDENT, s),
        ("skill_evidence", TEACHER, t),
        ("skill_guidance", TEACHER, t),
        ("main", STUDENT, s),
        ("grounding", TEACHER, t),
        ("main", STUDENT, s),
    ]
    models = trace.episode["config"]["models"]
    assert (models["main"]["base_url"], models["main"]["api_key_env"]) == (s, "STUDENT_KEY")
    for role in ("imagination", "skill", "grounding"):
        assert (models[role]["model"], models[role]["base_url"], models[role]["api_key_env"]) == (
            TEACHER,
            t,
            "TEACHER_KEY",
        )
    everything = "".join(p.read_text(errors="replace") for p in out.rglob("*") if p.suffix in (".json", ".jsonl"))
    assert STUDENT_KEY not in everything and TEACHER_KEY not in everything  # a key's variable, never the key


def test_skill_learning_roles_each_talk_to_their_own_endpoint(tmp_path, monkeypatch):
    """`waa skills learn` with the Learner on one server and --editor/--reviewer-base-url on another: each server
    gets only its roles' requests under its model name, and the recorded model calls name both endpoints."""
    for var in ("WAA_API_KEY", "WAA_MODEL", "WAA_BASE_URL"):
        monkeypatch.delenv(var, raising=False)
    demo = libero_file(tmp_path / "stove.hdf5", n_demos=1)
    lib = tmp_path / "evolved"
    learner = Script(learner=[{"candidates": [candidate(FRAMES)]}])
    others = Script(editor=[proposal(FRAMES)], reviewer=[ACCEPT])
    with FakeOpenAI(learner) as a, FakeOpenAI(others) as b:
        argv = ["skills", "learn", "--demos", str(demo), "--library", str(lib), "--from", "seed", "--no-restore"]
        argv += ["--model", "learner-m", "--base-url", a.base_url]
        for role in ("editor", "reviewer"):
            argv += [f"--{role}-model", f"{role}-m", f"--{role}-base-url", b.base_url]
        assert main(argv) == 0
    assert a.errors == [] and b.errors == []
    assert [(role_by_prompt(r), r["model"]) for r in a.requests] == [("learner", "learner-m")]
    assert [(role_by_prompt(r), r["model"]) for r in b.requests] == [("editor", "editor-m"), ("reviewer", "reviewer-m")]
    edit = versions(lib)[-1].edit
    recorded = [json.loads(line) for line in (lib / edit["calls"]).read_text().splitlines() if line.strip()]
    where = {(c["role"], c["base_url"]) for c in recorded}
    assert where == {("learner", a.base_url), ("editor", b.base_url), ("reviewer", b.base_url)}


def test_learn_reads_the_evolution_endpoints_from_an_episode_document(tmp_path):
    """`waa skills learn --config FILE` takes models.main / learner / editor / reviewer from the document (an older
    one too); its flags override the document; a role elsewhere does not borrow main's key variable."""
    import argparse

    from waa.config_codec import dump_file
    from waa.episode import EpisodeConfig
    from waa.skills.evolution.cli import add_parsers, learn_endpoints

    parser = argparse.ArgumentParser()
    add_parsers(parser.add_subparsers())
    doc = {"models": {"main": {"model": "m", "base_url": "http://a/v1", "api_key_env": "A_KEY"}}}
    doc["models"]["reviewer"] = {"model": "r", "base_url": "http://b/v1"}
    path = dump_file(EpisodeConfig.from_dict(doc), tmp_path / "episode.yaml")
    demos, lib = tmp_path / "demos", str(tmp_path / "lib")  # --demos must exist (its flag checks it)
    demos.mkdir()
    argv = ["learn", "--demos", str(demos), "--library", lib, "--config", str(path), "--editor-model", "e"]
    got = learn_endpoints(parser.parse_args(argv))
    where = {role: (c.model, c.base_url, c.api_key_env) for role, c in got.items()}
    assert where == {
        "learner": ("m", "http://a/v1", "A_KEY"),
        "editor": ("e", "http://a/v1", "A_KEY"),
        "reviewer": ("r", "http://b/v1", None),
    }
    old = tmp_path / "old.json"
    old.write_text(json.dumps({"models": {"model": "m0", "endpoint": {"base_url": "http://old/v1"}}}))
    got = learn_endpoints(parser.parse_args(["learn", "--demos", str(demos), "--library", lib, "--config", str(old)]))
    assert {(c.model, c.base_url) for c in got.values()} == {("m0", "http://old/v1")}
