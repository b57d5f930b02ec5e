"""A skill library: a folder of skill folders plus a manifest, identified by name, version and content hash.

::

    <library>/library.yaml      name, version, description
    <library>/<skill>/...       one folder per skill (see :mod:`waa.skills.format`)

The content hash (SHA-256 over every file's relative path and bytes) changes with any edit,
so a trace or a results row names exactly which library text and images the agent had.
"""

from __future__ import annotations

import difflib
import hashlib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from waa.skills.errors import SkillNotFound, SkillValidationError
from waa.skills.format import SKILL_FILE, Skill
from waa.skills.frontmatter import read_yaml
from waa.skills.parse import _Checker, parse_skill
from waa.skills.problems import Problem
from waa.skills.recorded import check_tree, open_folder
from waa.traces.recorded import RecordedFolder

MANIFEST = "library.yaml"
MANIFEST_FIELDS = ("name", "version", "description")
#: ``--skills`` values that name a shipped library (package data): ``seed`` is the paper's starting
#: condition (text-only, from the tool API, no stove procedure); ``expert`` the fuller hand-written one.
BUILTIN = ("seed", "expert")
NO_SKILLS = "none"


def builtin_path(name: str = "seed") -> Path:
    """A shipped library's folder (package data)."""
    if name not in BUILTIN:
        raise ValueError(f"no shipped library {name!r}; they are {', '.join(BUILTIN)}")
    return Path(str(resources.files("waa.skills") / name))


def seed_path() -> Path:
    """The shipped seed library (package data)."""
    return builtin_path("seed")


def resolve(spec: str | Path | None) -> Path | None:
    """``--skills`` value -> library folder: ``none`` (or ``None``) -> ``None``, ``seed`` / ``expert`` -> a shipped one,
    ``PATH@VERSION`` -> that version's frozen snapshot (see :mod:`waa.skills.history`)."""
    if spec is None or str(spec).strip().lower() == NO_SKILLS:
        return None
    if str(spec) in BUILTIN:
        return builtin_path(str(spec))
    base, at, version = str(spec).rpartition("@")
    if at and base and not Path(spec).expanduser().exists():  # PATH@VERSION: a frozen version (issue 12)
        from waa.skills.history import frozen

        return frozen(Path(base).expanduser(), version)
    return Path(spec).expanduser()


def content_hash(root: Path) -> str:
    """``sha256:<hex>`` over the relative path and bytes of every file under ``root`` (hidden ones skipped).

    Files are read through the folder (links out of it are skipped, never read) in chunks, in the order of
    their sorted path parts.
    """
    folder = open_folder(root)
    h = hashlib.sha256()
    rels = [r for r in folder.walk() if not any(p.startswith(".") or p == "__pycache__" for p in r.split("/"))]
    for rel in sorted(rels, key=lambda r: r.split("/")):
        path = folder.file(rel)
        h.update(rel.encode() + b"\0" + str(path.stat().st_size).encode() + b"\0")
        with open(path, "rb") as f:
            while chunk := f.read(1 << 20):
                h.update(chunk)
    return "sha256:" + h.hexdigest()


@dataclass(frozen=True)
class LibraryInfo:
    """Identity of a library, recorded in traces and results rows."""

    name: str
    version: str
    hash: str
    path: str
    skills: int

    def to_record(self) -> dict[str, Any]:
        return {"name": self.name, "version": self.version, "hash": self.hash, "path": self.path, "skills": self.skills}


def skill_folders(root: Path) -> list[Path]:
    """Sub-folders of ``root`` that are meant as skills (every non-hidden folder)."""
    return sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith((".", "_")))


def check_library(root: Path) -> tuple[dict[str, Any], dict[str, Skill], list[Problem]]:
    """Manifest, valid skills and every problem of the library at ``root`` (or of one skill folder).

    Raises:
        RecordedDataError: If the library holds a link out of it, a file over its limit, or names a path it
            may not (see :mod:`waa.skills.recorded`); nothing of it is read further.
    """
    problems: list[Problem] = []
    if not Path(root).is_dir():
        return {}, {}, [Problem(root, 0, "no such folder")]
    folder = open_folder(root)
    check_tree(folder)
    if folder.path(SKILL_FILE, must_exist=False).is_file():  # a single skill folder
        s = parse_skill(folder, problems)
        return {"name": Path(root).name, "version": s.version if s else ""}, ({s.name: s} if s else {}), problems
    manifest: dict[str, Any] = {}
    if not folder.path(MANIFEST, must_exist=False).is_file():
        problems.append(
            Problem(Path(root) / MANIFEST, 0, f"missing {MANIFEST} (name, version, description of the library)")
        )
    else:
        manifest = _manifest(folder, problems)
    skills: dict[str, Skill] = {}
    names = [p.name for p in skill_folders(folder.root)]
    if not names:
        problems.append(Problem(root, 0, "the library holds no skill folders"))
    for name in names:
        s = parse_skill(folder.subfolder(name), problems)
        if s is not None:
            skills[s.name] = s
    return manifest, skills, problems


def _manifest(folder: RecordedFolder, problems: list[Problem]) -> dict[str, Any]:
    mf = read_yaml(folder, MANIFEST)
    problems += mf.problems
    if mf.problems:
        return {}
    c = _Checker(mf, problems)
    c.unknown_keys(mf.data, MANIFEST_FIELDS)
    c.ident(mf.data, "name")
    if not str(mf.data.get("version", "")).strip():
        c.add(mf.line("version"), "missing field 'version'")
    c.text(mf.data, "description", 300, required=False)
    return mf.data


class SkillLibrary:
    """A validated library (build with :meth:`load`)."""

    def __init__(self, root: Path, manifest: dict[str, Any], skills: dict[str, Skill]) -> None:
        self.root = root
        self.skills = skills
        self.info = LibraryInfo(
            str(manifest.get("name", root.name)),
            str(manifest.get("version", "")),
            content_hash(root),
            str(root),
            len(skills),
        )

    @classmethod
    def load(cls, path: str | Path) -> SkillLibrary:
        """Load and validate every skill.

        Raises:
            SkillValidationError: If anything in the library is broken (nothing is loaded then).
            RecordedDataError: If the library is refused as recorded data (a link out, a file over its
                limit, a YAML tag, a corrupt image ...; see :mod:`waa.skills.recorded`).
        """
        root = Path(path).resolve()
        manifest, skills, problems = check_library(root)
        if problems:
            raise SkillValidationError(f"skill library {root}", problems)
        return cls(root, manifest, skills)

    def names(self) -> list[str]:
        return list(self.skills)

    def get(self, name: str) -> Skill:
        """The skill ``name``.

        Raises:
            SkillNotFound: With the closest name and the list of skills.
        """
        if name in self.skills:
            return self.skills[name]
        hint = difflib.get_close_matches(name, self.names(), n=1)
        extra = f" Did you mean {hint[0]!r}?" if hint else ""
        raise SkillNotFound(f"no skill {name!r} in library {self.info.name}.{extra} Skills: {', '.join(self.names())}")

    def catalogue(self) -> str:
        """One line per skill: ``- name: description`` (what the main agent's system prompt lists)."""
        return "\n".join(f"- {s.name}: {s.description}" for s in self.skills.values())


def load_library(spec: str | Path | None) -> SkillLibrary | None:
    """``--skills`` value -> a validated library, or ``None`` for ``none``."""
    root = resolve(spec)
    return None if root is None else SkillLibrary.load(root)
