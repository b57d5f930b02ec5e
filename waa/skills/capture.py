"""Capture a Canvas panel from a recorded turn into a skill's state card as a reference image.

The turn's Canvas PNG is cropped to the panel's rectangle; the crop's calibration (panel
name, rectangle, camera) is written beside it, read from the turn record's
``extra["canvas_calibration"]`` (``Canvas.calibration()``, written by the episode loop) or from a
``canvas/turn_NNNN.json`` beside the PNG. The state card is updated, then the whole skill is
validated again.

The episode and the skill both come from elsewhere: the turn's files are read through the episode's
folder (:mod:`waa.skills.demos.episode`), and the skill is refused before anything is written into
it when a link in it leads outside (a write through it would land there).
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from waa.skills.demos.episode import RecordedEpisode, open_episode
from waa.skills.errors import CaptureError, SkillValidationError
from waa.skills.format import POLARITIES, SKILL_FILE, STATE_FILE, STATES_DIR
from waa.skills.frontmatter import read_marked, write_marked
from waa.skills.parse import ID_PATTERN, parse_skill, state_names
from waa.skills.problems import Problem
from waa.skills.recorded import check_tree, finite_in, open_folder
from waa.traces.errors import RecordedDataError
from waa.traces.recorded import RecordedFolder


@dataclass(frozen=True)
class CaptureRequest:
    """What to capture and where.

    Attributes:
        run_dir: Episode folder.
        turn: 1-based turn number.
        panel: Panel name (``now``, ``contact_front``, ``contact_side``, ``wrist``).
        state_dir: Target ``<skill>/states/<state>`` folder (the skill must exist).
        polarity: ``positive`` or ``negative``.
        reference_id: Id of the new reference (default ``<state>_<panel>_t<turn>``).
        caption: What the crop shows.
        holds: What holds in the state (required when the state card is new).
        checks: Observable outcome checks (required when the state card is new).
    """

    run_dir: Path
    turn: int
    panel: str
    state_dir: Path
    polarity: str = "positive"
    reference_id: str | None = None
    caption: str = ""
    holds: str | None = None
    checks: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.turn < 1:
            raise CaptureError(f"--turn must be >= 1, got {self.turn}")
        if self.polarity not in POLARITIES:
            raise CaptureError(f"polarity must be one of {', '.join(POLARITIES)}, got {self.polarity!r}")


def turn_calibration(episode: RecordedEpisode, record: Any) -> dict[str, Any]:
    """The Canvas calibration of a recorded turn (from its record, else the JSON beside its Canvas).

    Raises:
        CaptureError: If the trace did not record it.
        RecordedDataError: If the JSON beside the Canvas leaves the folder or does not decode.
    """
    extra = getattr(record, "extra", None) or {}
    cal = extra.get("canvas_calibration") or extra.get("canvas_panels") or getattr(record, "canvas_calibration", None)
    if not cal:
        cal = episode.canvas_sidecar(record)
    if cal:
        if not isinstance(cal, dict):
            raise CaptureError(f"turn {record.turn} of {episode.folder.given}: the Canvas calibration is no object")
        return finite_in(cal, f"{episode.folder.given}: turn {record.turn} Canvas calibration")
    raise CaptureError(
        f"turn {record.turn} of {episode.folder.given} has no Canvas calibration (neither extra.canvas_calibration "
        f"in turns.jsonl nor {record.canvas and Path(record.canvas).with_suffix('.json')}); "
        "it was recorded by an older writer"
    )


def _panel(cal: dict[str, Any], name: str, turn: int) -> dict[str, Any]:
    panels = cal.get("panels") or []
    if not isinstance(panels, list):
        raise CaptureError(f"turn {turn}: the Canvas calibration's 'panels' is no list")
    panels = [p for p in panels if isinstance(p, dict)]
    for p in panels:
        if p.get("name") == name:
            return p
    names = ", ".join(str(p.get("name")) for p in panels) or "none"
    raise CaptureError(f"turn {turn} has no panel {name!r}; its panels are: {names}")


def _rect(panel: dict[str, Any], name: str) -> tuple[int, int, int, int]:
    rect = panel.get("rect")
    if (
        not isinstance(rect, list)
        or len(rect) != 4
        or not all(isinstance(v, int) and not isinstance(v, bool) for v in rect)
    ):
        raise CaptureError(f"panel {name}: 'rect' must be four whole numbers [x, y, width, height] (got {rect!r})")
    x0, y0, w, h = rect
    return x0, y0, w, h


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9_\-]+", "_", text.lower()).strip("_")


def capture(req: CaptureRequest) -> Path:
    """Write the crop, its calibration and the updated state card; returns the PNG path.

    Raises:
        CaptureError: Missing trace, turn, panel, calibration, skill, or state text.
        SkillValidationError: If the skill does not validate after the capture (the files stay for editing).
    """
    from waa.traces.errors import TraceFormatError

    state_dir = req.state_dir
    skill_dir = state_dir.parent.parent
    if state_dir.parent.name != STATES_DIR or not (skill_dir / SKILL_FILE).is_file():
        raise CaptureError(
            f"--to must name <skill>/states/<state> (or SKILL/STATE) of an existing skill with a {SKILL_FILE}; "
            f"{skill_dir / SKILL_FILE} does not exist"
        )
    state = state_dir.name
    if not ID_PATTERN.match(state):
        raise CaptureError(f"state id {state!r} must be lower-case letters, digits, '_' or '-'")
    skill = open_folder(skill_dir)
    check_tree(skill)  # before anything is written into it: no link may lead a write outside
    state_rel = f"{STATES_DIR}/{state}"
    try:
        episode = open_episode(req.run_dir)
        record = episode.trace.turn(req.turn)
    except RecordedDataError:
        raise
    except (TraceFormatError, KeyError) as e:
        raise CaptureError(str(e).strip("'\"")) from None
    panel = _panel(turn_calibration(episode, record), req.panel, req.turn)
    canvas = episode.canvas(record)
    if canvas is None:
        raise CaptureError(f"turn {req.turn} of {req.run_dir} has no Canvas image")
    x0, y0, w, h = _rect(panel, req.panel)
    if x0 < 0 or y0 < 0 or x0 + w > canvas.width or y0 + h > canvas.height or w < 1 or h < 1:
        raise CaptureError(f"panel {req.panel} rect {panel['rect']} lies outside the {canvas.size} Canvas")
    rid = req.reference_id or _slug(f"{state}_{req.panel}_t{req.turn}")
    if not ID_PATTERN.match(rid):
        raise CaptureError(f"reference id {rid!r} must be lower-case letters, digits, '_' or '-'")

    card = state_dir / STATE_FILE
    if skill.path(f"{state_rel}/{STATE_FILE}", "state card", must_exist=False).is_file():
        mf = read_marked(skill, f"{state_rel}/{STATE_FILE}")
        if mf.problems:
            raise SkillValidationError(f"state card {card}", mf.problems)
        data, body = mf.data, mf.body
    else:
        if not req.holds or not req.checks:
            raise CaptureError(f"{card} is new: give --holds TEXT and at least one --check TEXT for the state card")
        data, body = {"id": state, "holds": req.holds, "checks": list(req.checks), "references": []}, ""
    refs = list(data.get("references") or [])
    used = _used_reference_ids(skill)
    if rid in used:
        raise CaptureError(f"reference id {rid!r} is already used in {used[rid]}; pass another --id")

    state_dir.mkdir(parents=True, exist_ok=True)
    canvas.crop((x0, y0, x0 + w, y0 + h)).save(state_dir / f"{rid}.png")
    source = {"run": str(req.run_dir), "turn": req.turn, "canvas": record.canvas}
    calib = {"panel": panel.get("name"), "title": panel.get("title"), "rect": [x0, y0, w, h]}
    calib.update({"canvas_size": [canvas.width, canvas.height], "camera": panel.get("camera"), "source": source})
    (state_dir / f"{rid}.json").write_text(json.dumps(calib, indent=1), encoding="utf-8")
    ref = {"id": rid, "image": f"{rid}.png", "polarity": req.polarity, "panel": req.panel}
    ref.update({"calibration": f"{rid}.json", "caption": req.caption or f"{req.panel} at turn {req.turn}"})
    ref["source"] = {"run": str(req.run_dir), "turn": req.turn}
    data["references"] = [*refs, ref]
    write_marked(card, data, body)

    problems: list[Problem] = []
    parse_skill(skill_dir, problems)
    if problems:
        raise SkillValidationError(f"skill {skill_dir} after the capture", problems)
    return state_dir / f"{rid}.png"


def _used_reference_ids(skill: RecordedFolder) -> dict[str, Path]:
    out: dict[str, Path] = {}
    if not skill.path(STATES_DIR, "states folder", must_exist=False).is_dir():
        return out
    for name in state_names(skill):
        rel = f"{STATES_DIR}/{name}/{STATE_FILE}"
        if not skill.path(rel, "state card", must_exist=False).is_file():
            continue
        refs = read_marked(skill, rel).data.get("references") or []
        for r in refs if isinstance(refs, list) else []:
            if isinstance(r, dict) and isinstance(r.get("id"), str):
                out[r["id"]] = Path(skill.name(rel))
    return out
