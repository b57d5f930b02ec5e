"""Staging an edit: a complete copy of the library with the edit applied, validated before anything is written.

The live library is never touched here; :mod:`waa.skills.history` turns a staged copy into a
new version. Reference images are demonstration frames (a trace's whole Canvas, an HDF5
camera image) with a calibration file naming their source.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from PIL import Image

from waa.skills.demos.types import Demonstration
from waa.skills.evolution.edits import EditProposal, StateProposal
from waa.skills.format import MAX_IMAGE_BYTES, REQUIRED_SECTIONS, SKILL_FILE, STATE_FILE, STATES_DIR, Skill
from waa.skills.frontmatter import read_marked, read_yaml, write_marked
from waa.skills.library import MANIFEST, check_library
from waa.skills.parse import state_names
from waa.skills.problems import Problem
from waa.skills.recorded import check_tree, open_folder

_IMAGE_MAX_SIDE = 768


def next_version(version: str) -> str:
    """``"3"`` -> ``"4"``, ``"1.2"`` -> ``"1.3"``; anything else gets ``.1`` appended."""
    head, _, tail = str(version).rpartition(".")
    if tail.isdigit():
        return f"{head}.{int(tail) + 1}" if head else str(int(tail) + 1)
    return f"{version}.1"


def copy_library(src: Path, dst: Path) -> None:
    """Copy a library's visible files (the history and other hidden entries stay behind)."""
    shutil.copytree(src, dst, ignore=lambda d, names: [n for n in names if n.startswith(".")])


def _body(title: str, sections: dict[str, str]) -> str:
    order = [s for s in REQUIRED_SECTIONS if s in sections] + [s for s in sections if s not in REQUIRED_SECTIONS]
    return f"# {title}\n\n" + "\n\n".join(f"## {s}\n{sections[s].strip()}" for s in order) + "\n"


def _save_frame(image: np.ndarray, path: Path) -> tuple[int, int]:
    img = Image.fromarray(np.asarray(image, np.uint8))
    if max(img.size) > _IMAGE_MAX_SIDE:
        s = _IMAGE_MAX_SIDE / max(img.size)
        img = img.resize((max(1, round(img.width * s)), max(1, round(img.height * s))), Image.LANCZOS)
    img.save(path, "PNG", compress_level=6)
    if path.stat().st_size > MAX_IMAGE_BYTES:
        img.convert("RGB").quantize(128).save(path, "PNG")
    return img.width, img.height


def panel_of(calibration: dict[str, Any] | None, name: str | None) -> dict[str, Any] | None:
    """The panel ``name`` of a Canvas calibration, if both exist."""
    for p in (calibration or {}).get("panels") or []:
        if name and p.get("name") == name:
            return p
    return None


def _crop(image: np.ndarray, panel: dict[str, Any]) -> np.ndarray | None:
    x, y, w, h = (int(v) for v in panel["rect"])
    if x < 0 or y < 0 or w < 1 or h < 1 or y + h > image.shape[0] or x + w > image.shape[1]:
        return None
    return image[y : y + h, x : x + w]


def _write_state(folder: Path, sp: StateProposal, demo: Demonstration, used: set[str]) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    refs = []
    for r in sp.references:
        frame = int(r["frame"])
        image = demo.load_image(frame)
        if image is None:
            continue  # a partial frame has no image: the card keeps its text
        rid, k = f"{sp.id}_f{frame}", 2
        while rid in used:
            rid, k = f"{sp.id}_f{frame}_{k}", k + 1
        used.add(rid)
        source = {"demonstration": demo.name, "path": str(demo.path), "frame": frame}
        cal = demo.frame(frame).calibration
        panel_cal = panel_of(cal, r.get("panel"))
        crop = _crop(image, panel_cal) if panel_cal else None
        if crop is not None:  # one Canvas panel with its own camera, as `waa skills capture` stores it
            _save_frame(crop, folder / f"{rid}.png")
            panel = str(panel_cal["name"])
            calib = {"panel": panel, "title": panel_cal.get("title"), "rect": list(panel_cal["rect"])}
            calib.update({"canvas_size": [image.shape[1], image.shape[0]], "camera": panel_cal.get("camera")})
            calib["source"] = source
        else:
            w, h = _save_frame(image, folder / f"{rid}.png")
            panel = "canvas" if demo.source == "trace" else "camera"
            calib = {"panel": panel, "rect": [0, 0, w, h], "camera": None, "source": source}
            calib["note"] = "the whole frame" + ("" if cal else "; no per-panel calibration was recorded with it")
        (folder / f"{rid}.json").write_text(json.dumps(calib, indent=1), encoding="utf-8")
        caption = str(r.get("caption") or f"frame {frame} of {demo.name}")[:200]
        refs.append(
            {
                "id": rid,
                "image": f"{rid}.png",
                "polarity": r.get("polarity", "positive"),
                "panel": panel,
                "calibration": f"{rid}.json",
                "caption": caption,
                "source": {"run": str(demo.path), "turn": frame},
            }
        )
    write_marked(folder / STATE_FILE, {"id": sp.id, "holds": sp.holds, "checks": sp.checks, "references": refs}, "")


def _used_ids(skill_dir: Path, replaced: set[str]) -> set[str]:
    out: set[str] = set()
    skill = open_folder(skill_dir)
    if not skill.path(STATES_DIR, "states folder", must_exist=False).is_dir():
        return out
    for name in state_names(skill):
        rel = f"{STATES_DIR}/{name}/{STATE_FILE}"
        if name in replaced or not skill.path(rel, "state card", must_exist=False).is_file():
            continue
        refs = read_marked(skill, rel).data.get("references") or []
        for r in refs if isinstance(refs, list) else []:
            if isinstance(r, dict):
                out.add(str(r.get("id")))
    return out


def stage_edit(
    live: Path,
    staged: Path,
    proposal: EditProposal,
    demo: Demonstration,
    provenance: dict[str, Any],
    existing: Skill | None,
) -> tuple[str, list[Problem]]:
    """Write the library with ``proposal`` applied into ``staged``; returns (new version, problems).

    Args:
        live: The current library folder (only read).
        staged: A folder that does not exist yet.
        proposal: An add, revise or retire.
        demo: The source demonstration (its frames become reference images).
        provenance: Recorded in the skill's front matter (source, demonstration, frames ...).
        existing: The skill being revised or retired.
    """
    live_folder = open_folder(live)
    check_tree(live_folder)  # the copy below follows links: none may lead outside
    copy_library(live, staged)
    manifest = dict(read_yaml(live_folder, MANIFEST).data)
    version = next_version(str(manifest.get("version", "0")))
    manifest["version"] = version
    (staged / MANIFEST).write_text(yaml.safe_dump(manifest, sort_keys=False, allow_unicode=True), encoding="utf-8")
    folder = staged / proposal.skill
    extra: list[Problem] = []
    if proposal.operation == "retire":
        shutil.rmtree(folder)
    else:
        if existing is not None and proposal.when_to_use != existing.when_to_use and not proposal.applicability_change:
            extra.append(
                Problem(
                    folder / SKILL_FILE,
                    0,
                    "when_to_use changed: keep the existing conditions, or say "
                    "in 'applicability_change' which evidence contradicts them",
                )
            )
        folder.mkdir(exist_ok=True)
        skill_version = next_version(existing.version) if existing is not None else "1"
        prov = dict(provenance, library_version=version)
        if existing is not None:
            prov["revises"] = {"version": existing.version, "source": existing.provenance.get("source")}
        front = {
            "name": proposal.skill,
            "description": proposal.description,
            "when_to_use": proposal.when_to_use,
            "version": skill_version,
            "provenance": prov,
        }
        title = existing.body.strip().split("\n", 1)[0].lstrip("# ").strip() if existing else proposal.skill
        write_marked(folder / SKILL_FILE, front, _body(title or proposal.skill, proposal.sections))
        replaced = {s.id for s in proposal.states}
        used = _used_ids(folder, replaced)
        for sp in proposal.states:
            shutil.rmtree(folder / STATES_DIR / sp.id, ignore_errors=True)
            _write_state(folder / STATES_DIR / sp.id, sp, demo, used)
    _, _, problems = check_library(staged)
    return version, extra + problems
