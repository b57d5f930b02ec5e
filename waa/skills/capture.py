"""Capture a Canvas panel from a recorded turn into a skill's state card as a reference image.

The turn's Canvas PNG is cropped to the panel's rectangle; the crop's calibration (panel
name, rectangle, camera) is written beside it, read from the turn record's
``extra["canvas_calibration"]`` (``Canvas.calibration()``, written by the episode loop) or from a
``canvas/turn_NNNN.json`` beside the PNG. The state card is updated, then the whole skill is
validated again.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from waa.skills.errors import CaptureError, SkillValidationError
from waa.skills.format import POLARITIES, SKILL_FILE, STATE_FILE
from waa.skills.frontmatter import read_marked, write_marked
from waa.skills.parse import ID_PATTERN, parse_skill
from waa.skills.problems import Problem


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


def turn_calibration(run_dir: Path, record: Any) -> dict[str, Any]:
    """The Canvas calibration of a recorded turn.

    Raises:
        CaptureError: If the trace did not record it.
    """
    extra = getattr(record, "extra", None) or {}
    cal = extra.get("canvas_calibration") or extra.get("canvas_panels") or getattr(record, "canvas_calibration", None)
    if cal:
        return cal
    if record.canvas:
        side = (run_dir / record.canvas).with_suffix(".json")
        if side.is_file():
            return json.loads(side.read_text(encoding="utf-8"))
    raise CaptureError(
        f"turn {record.turn} of {run_dir} has no Canvas calibration (neither extra.canvas_calibration in turns.jsonl "
        f"nor {record.canvas and Path(record.canvas).with_suffix('.json')}); it was recorded by an older writer"
    )


def _panel(cal: dict[str, Any], name: str, turn: int) -> dict[str, Any]:
    panels = cal.get("panels") or []
    for p in panels:
        if p.get("name") == name:
            return p
    names = ", ".join(str(p.get("name")) for p in panels) or "none"
    raise CaptureError(f"turn {turn} has no panel {name!r}; its panels are: {names}")


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9_\-]+", "_", text.lower()).strip("_")


def capture(req: CaptureRequest) -> Path:
    """Write the crop, its calibration and the updated state card; returns the PNG path.

    Raises:
        CaptureError: Missing trace, turn, panel, calibration, skill, or state text.
        SkillValidationError: If the skill does not validate after the capture (the files stay for editing).
    """
    from waa.traces.errors import TraceFormatError
    from waa.traces.reader import EpisodeTrace

    state_dir = req.state_dir
    skill_dir = state_dir.parent.parent
    if state_dir.parent.name != "states" or not (skill_dir / SKILL_FILE).is_file():
        raise CaptureError(
            f"--to must name <skill>/states/<state> (or SKILL/STATE) of an existing skill with a {SKILL_FILE}; "
            f"{skill_dir / SKILL_FILE} does not exist"
        )
    state = state_dir.name
    if not ID_PATTERN.match(state):
        raise CaptureError(f"state id {state!r} must be lower-case letters, digits, '_' or '-'")
    try:
        trace = EpisodeTrace.open(req.run_dir)
        record = trace.turn(req.turn)
    except (TraceFormatError, KeyError) as e:
        raise CaptureError(str(e).strip("'\"")) from None
    panel = _panel(turn_calibration(trace.folder, record), req.panel, req.turn)
    canvas = trace.load_canvas(record)
    if canvas is None:
        raise CaptureError(f"turn {req.turn} of {req.run_dir} has no Canvas image")
    x0, y0, w, h = (int(v) for v in panel["rect"])
    if x0 < 0 or y0 < 0 or x0 + w > canvas.width or y0 + h > canvas.height or w < 1 or h < 1:
        raise CaptureError(f"panel {req.panel} rect {panel['rect']} lies outside the {canvas.size} Canvas")
    rid = req.reference_id or _slug(f"{state}_{req.panel}_t{req.turn}")
    if not ID_PATTERN.match(rid):
        raise CaptureError(f"reference id {rid!r} must be lower-case letters, digits, '_' or '-'")

    card = state_dir / STATE_FILE
    if card.is_file():
        mf = read_marked(card)
        if mf.problems:
            raise SkillValidationError(f"state card {card}", mf.problems)
        data, body = mf.data, mf.body
    else:
        if not req.holds or not req.checks:
            raise CaptureError(f"{card} is new: give --holds TEXT and at least one --check TEXT for the state card")
        data, body = {"id": state, "holds": req.holds, "checks": list(req.checks), "references": []}, ""
    refs = list(data.get("references") or [])
    used = _used_reference_ids(skill_dir)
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


def _used_reference_ids(skill_dir: Path) -> dict[str, Path]:
    out: dict[str, Path] = {}
    for card in sorted((skill_dir / "states").glob(f"*/{STATE_FILE}")):
        mf = read_marked(card)
        for r in mf.data.get("references") or []:
            if isinstance(r, dict) and isinstance(r.get("id"), str):
                out[r["id"]] = card
    return out
