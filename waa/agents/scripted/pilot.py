"""The scripted pilot: a deterministic expert that plays the harness's tools.

It reads the goal from the instruction (:mod:`~waa.agents.scripted.instruction`),
grounds objects with ``detect_region`` / ``locate_point``, picks among look-alikes
with the instruction's spatial words, rehearses every motion before executing it and
corrects residuals with drags it computes from the Canvas calibration. It is the
offline default pilot, the end-to-end test driver and the demonstrator.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Generator
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from waa.agents.pilot import Pilot, PilotAction, PilotView, register_pilot
from waa.agents.scripted import (
    articulated,
    drawer_close,
    drawer_hook,
    grasping,
    hinge,
    knob,
    naming,
    push,
    refusals,
    sim_data,
    skills,
)
from waa.agents.scripted.instruction import InstructionParseError, ObjectPhrase, Selector, Step, parse_instruction
from waa.agents.scripted.select import choose_instance
from waa.agents.scripted.skills import Skill, SkillFailed
from waa.agents.scripted.strategies import attempt
from waa.tools.definition import ToolClass
from waa.tools.main_tools import main_definitions

#: Spatial adjectives that pick one look-alike when they lead a noun ("the right moka pot").
_SIDE_WORDS = ("left", "right", "front", "back", "middle")

#: Other points of a goal to carry an object over when the first is hemmed in.
_ALTERNATIVES = {"stove burner": ("stove",)}

#: Queries whose answer depends only on the scene and their arguments: asked again before anything
#: was executed, the earlier answer (its ids stay valid) serves instead of another turn. A
#: ``propose_grasps`` also declares its region the contact target, so its answer serves only while
#: it is still the latest one asked.
_REUSABLE = frozenset({"detect_region", "locate_point", "propose_grasps"})
_EXECUTION = frozenset(d.name for d in main_definitions() if d.tool_class is ToolClass.EXECUTION)


def _call_key(call: tuple) -> str:
    return call[0] + json.dumps(call[1], sort_keys=True)


@dataclass
class ScriptedConfig:
    """Knobs of the scripted expert."""

    max_grasp_seeds: int = 4  # candidates tried before giving up on an object
    release_gap_m: float = 0.015  # held object's bottom above the target surface at release
    reuse_queries: bool = True  # answer a repeated detect / locate / grasp proposal from memory until an execution

    def __post_init__(self) -> None:
        if self.max_grasp_seeds < 1 or not 0.0 <= self.release_gap_m <= 0.1:
            raise ValueError("max_grasp_seeds >= 1 and release_gap_m in [0, 0.1] m")


@register_pilot("scripted")
class ScriptedPilot(Pilot):
    """See the module docstring."""

    def __init__(self, config: ScriptedConfig | None = None, **options: Any) -> None:
        """``options`` override fields of ``config`` (``--pilot-option max_grasp_seeds=6``)."""
        self.config = replace(config or ScriptedConfig(), **options) if options else config or ScriptedConfig()
        self.view: PilotView | None = None
        self._gen: Generator | None = None
        self._started = False
        self.outcome: str = ""
        #: Orientation (xyzw) of the hand holding an object, from its grasp's rehearsal.
        self.hand_quat: list[float] | None = None
        #: Every strategy refused so far, with its reason (listed when the episode is given up).
        self.refused: list[str] = []
        #: The drawer the last step opened, closed or put something into ("... and close it").
        self._drawer = ""
        #: Fixtures that refused grasp rehearsals touched, in order (a slide clear of them is a strategy).
        self.grasp_blockers: list[str] = []
        self._step_start = 0  # len(self.refused) when the current step began
        #: The instruction's names the scene calls otherwise ("frying pan" -> chefmate_8_frypan_1).
        self.aliases: dict[str, str] = {}
        #: The previous pick-and-place step's target ("... and place them in the tray").
        self._prev_target: ObjectPhrase | None = None
        #: Objects that phrases with spatial words were resolved to ("the left bowl" -> akita_black_bowl_1).
        self._bound: dict[tuple[str, str], str] = {}
        #: Where each detected object was last seen (label -> centroid), for one the arm now hides.
        self.seen: dict[str, list[float]] = {}
        #: Whether the fingers are closed, from this pilot's own gripper calls (episodes start open).
        self.fingers_closed = False
        self._last_call: tuple | None = None  # the call the next feedback answers
        self._executions = 0  # execution-tool calls issued so far
        self._answers: dict[str, tuple[int, Any]] = {}  # query -> (executions then, its feedback)
        self._proposal = ""  # the latest propose_grasps issued (its region is the contact target)

    def describe(self) -> dict[str, Any]:
        return {"name": self.name, "kind": "scripted expert", "config": vars(self.config)}

    def reset(self, instruction: str) -> None:
        self.instruction = instruction
        self._gen = self._episode(instruction)
        self._started = False
        self.outcome = ""
        self.hand_quat = None
        self.refused = []
        self._drawer = ""
        self.grasp_blockers = []
        self.aliases = {}
        self._prev_target = None
        self._bound = {}
        self.seen = {}
        self.fingers_closed = False
        self._last_call = None
        self._executions = 0
        self._answers = {}
        self._proposal = ""

    def _note_gripper(self, feedback: Any) -> None:
        """Track the fingers through the answer to the previous gripper call."""
        tool = self._last_call[0] if self._last_call else ""
        if tool in ("open_gripper", "close_gripper") and feedback is not None and feedback.ok:
            self.fingers_closed = tool == "close_gripper"

    # ------------------------------------------------------------------ turn
    def _next_call(self, feedback: Any, first: bool) -> tuple:
        """The plan's next call for the harness, given the answer to the previous one; a repeated
        query before anything executed is answered from memory (raises ``StopIteration`` at the end)."""
        self._note_gripper(feedback)
        last = self._last_call
        if last is not None and last[0] in _REUSABLE and feedback is not None and feedback.ok:
            self._answers[_call_key(last)] = (self._executions, feedback)
        call = next(self._gen) if first else self._gen.send(feedback)
        while self.config.reuse_queries and call[0] in _REUSABLE:
            known = self._answers.get(_call_key(call))
            if known is None or known[0] != self._executions:
                break
            if call[0] == "propose_grasps" and _call_key(call) != self._proposal:
                break
            call = self._gen.send(known[1])
        if call[0] == "propose_grasps":
            self._proposal = _call_key(call)
        self._last_call = call
        self._executions += call[0] in _EXECUTION
        return call

    def act(self, view: PilotView) -> PilotAction:
        self.view = view
        try:
            call = self._next_call(view.feedback, first=not self._started)
            self._started = True
        except StopIteration:
            call = self._last_call = self._final_call()
        tool, args, intent = call
        text = f"OBSERVED: turn {view.turn}. INTENT: {intent}."
        return PilotAction(tool, args, text)

    def resume(self, history: list[tuple[str, dict[str, Any], Any]], view: PilotView) -> bool:
        """Replay the recorded feedback into a fresh plan, so a branch continues the recorded expert.

        The plan is deterministic given the feedback, so feeding it the parent's answers brings it
        to the same point; drags it computes meanwhile are discarded (the recorded calls stand).
        If the plan asks for a different tool than the one recorded (someone else piloted those
        turns), it starts afresh from the restored state instead.
        """
        self.view = view
        try:
            previous, first = None, True
            for tool, _, fb in history:
                call = self._next_call(previous, first)
                previous, first = fb, False
                if call[0] != tool:
                    raise LookupError(call[0])
            self._note_gripper(previous)
        except (StopIteration, LookupError):
            self.reset(self.instruction)
            return False
        self._started = bool(history)
        return True

    def _final_call(self) -> tuple[str, dict, str]:
        names = {t["function"]["name"] for t in self.view.tools}
        ok = self.outcome == "done"
        if "finish_task" in names:
            return ("finish_task", {"success": ok}, f"stop: {self.outcome or 'plan finished'}")
        return ("open_gripper", {}, "nothing left to do")

    # ------------------------------------------------------------------ plan
    def _episode(self, instruction: str) -> Generator:
        try:
            steps = parse_instruction(instruction)
        except InstructionParseError as e:
            self.outcome = f"cannot read the instruction: {e}"
            return
        try:
            for step in steps:
                yield from self._step(step)
            self.outcome = "done"
        except SkillFailed as e:
            self.outcome = f"failed: {e}"

    def _step(self, step: Step) -> Skill:
        n, gap = self.config.max_grasp_seeds, self.config.release_gap_m
        what = step.action.replace("_", " ")
        self._step_start, self.grasp_blockers = len(self.refused), []
        if step.action == "lift":
            q, region = yield from self._resolve(step.obj)

            def pick(region=region, closer=False, clear=False) -> Skill:
                if closer or clear:
                    yield from (push.slide_clear(self, q) if clear else push.pull_closer(self, q))
                    region = None
                yield from grasping.grasp(self, q, n, region)
                return (yield from skills.lift(self, 0.05))

            yield from attempt(
                self,
                f"lift the {q}",
                [
                    ("grasp and lift", pick),
                    ("slide it clear of what blocks the hand, then grasp", lambda: pick(None, clear=True)),
                    ("pull it closer, then grasp", lambda: pick(None, True)),
                ],
            )
        elif step.action == "pick_place":
            q, region = yield from self._resolve(step.obj)
            target = yield from self._resolve_target(step)
            self._prev_target = ObjectPhrase(target)  # by the name it resolved to: a stack's base, not "the right bowl"

            def carry(region=region, closer=False, clear=False) -> Skill:
                if closer or clear:
                    self._require_ungrasped(q)
                    yield from (push.slide_clear(self, q) if clear else push.pull_closer(self, q))
                    region = None
                held = yield from grasping.grasp(self, q, n, region)
                return (yield from skills.place(self, q, target, gap, held, _ALTERNATIVES.get(target, ())))

            def from_drawer(part: str) -> Skill:
                yield from articulated.open_drawer(self, part, travel=0.1, min_travel=0.03)
                return (yield from carry(None))

            tries = [
                ("grasp, carry and place", carry),
                ("grasp and carry it once more", lambda: self._again(lambda: carry(None))),
            ]
            sel = step.obj.selector if step.obj else None
            if sel is not None and sel.relation == "in" and sel.part in ("top", "middle", "bottom"):
                # an object in a drawer: pulling the drawer further out brings it nearer and clear of the cabinet
                tries.append((f"pull the {sel.part} drawer further out, then grasp", lambda: from_drawer(sel.part)))
            tries.append(("slide it clear of what blocks the hand, then grasp", lambda: carry(None, clear=True)))
            tries.append(("pull it closer, then grasp", lambda: carry(None, True)))
            into = target.removeprefix("inside of the ").removesuffix(" drawer")
            if into in ("top", "middle", "bottom"):
                self._drawer = into  # "... and close it"

                def open_then_carry() -> Skill:
                    if not self._transport_refused():
                        raise SkillFailed("not tried: it is the grasp, not the way into the drawer, that was refused")
                    yield from articulated.open_drawer(self, into)
                    return (yield from carry(None))

                # a drawer shut (or barely open) refuses the transport: open it, then carry
                tries.insert(2, (f"open the {into} drawer, then carry", open_then_carry))
            yield from attempt(self, f"put the {q} on the {target}", tries)
        elif step.action == "restack":
            top, region = yield from self._resolve(step.target)  # currently on top: move it aside first
            bottom, _ = yield from self._resolve(step.obj)
            held = yield from grasping.grasp(self, top, n, region)
            yield from skills.put_aside(self, top, bottom, held, gap)
            held = yield from grasping.grasp(self, bottom, n)
            yield from skills.place(self, bottom, top, gap, held)
        elif step.action in ("open", "close") and self._door_noun(step):
            noun = self._door_noun(step)
            skill = hinge.open_door if step.action == "open" else hinge.close_door
            yield from attempt(
                self, f"{what} the {noun}", [("swing the door with the fingertips", lambda: skill(self, noun))]
            )
        elif step.action in ("open", "close"):
            named = step.obj.noun.split() if step.obj else []  # "open the top drawer": the part in the noun
            named = (
                named[0] if len(named) == 2 and named[1] == "drawer" and named[0] in ("top", "middle", "bottom") else ""
            )
            part = step.part or named or self._drawer or "top"  # "... and close it": the drawer just used
            self._drawer = part

            def clear_then(skill: Callable[[], Skill], refusal: int) -> Skill:
                """Move a loose object that the ``refusal``-th refusal of this step says the hand touched
                out of the way, then run ``skill`` again."""
                said = (
                    self.refused[self._step_start + refusal] if len(self.refused) > self._step_start + refusal else ""
                )
                named = refusals.touched_in_note(said)  # (the note names what the hand touched by scene name)
                loose = [b for b in named if b != "floor" and "cabinet" not in b]
                for name in loose[:2]:
                    try:
                        held = yield from grasping.grasp(self, name, n)
                    except SkillFailed:
                        continue
                    yield from skills.put_aside(self, name, name, held, gap)
                    return (yield from skill())
                raise SkillFailed(f"not tried: no loose object to move ({', '.join(loose) or 'none named'})")

            if step.action == "open":
                grip = lambda: articulated.open_drawer(self, part)  # noqa: E731
                yield from attempt(
                    self,
                    f"open the {part} drawer",
                    [
                        ("grip the handle and pull", grip),
                        ("hook the fingertips behind the handle bar", lambda: drawer_hook.hook_open(self, part)),
                        ("hook the handle from above and pull", lambda: articulated.hook_open(self, part)),
                        ("move what stands in the hand's way aside, then grip and pull", lambda: clear_then(grip, 0)),
                    ],
                )
            else:
                shut = lambda: drawer_close.close_drawer(self, part)  # noqa: E731
                yield from attempt(
                    self,
                    f"close the {part} drawer",
                    [
                        ("push it shut", shut),
                        ("move what stands in front of it aside, then push", lambda: clear_then(shut, 0)),
                    ],
                )
        elif step.action in ("turn_on", "turn_off"):
            noun = step.obj.noun if step.obj else "stove"
            self._prev_target = ObjectPhrase(noun)  # "turn on the stove and put the frying pan on it"
            on, knob_q = step.action == "turn_on", f"{noun} knob"
            yield from attempt(
                self,
                f"{what} the {noun}",
                [
                    ("sweep the lever round", lambda: knob.turn_knob(self, knob_q, on)),
                    ("sweep it on a wider circle", lambda: knob.turn_knob(self, knob_q, on, radius=0.045)),
                ],
            )
        elif step.action == "push":
            q, _ = yield from self._resolve(step.obj)
            target = yield from self._resolve_target(step)

            def carry() -> Skill:
                held = yield from grasping.grasp(self, q, n)
                return (yield from skills.place(self, q, target, gap, held, _ALTERNATIVES.get(target, ())))

            yield from attempt(
                self,
                f"push the {q} to the {target}",
                [
                    ("push it with the fingertips", lambda: push.push_to(self, q, target)),
                    ("carry it there", carry),
                    ("carry it there once more", lambda: self._again(carry)),
                ],
            )
        else:
            raise SkillFailed(f"the scripted pilot has no skill for '{step.action}' yet")

    def _door_noun(self, step: Step) -> str:
        """The noun of a hinged door's body to open or close ("the microwave"; "... and close it" after
        putting something in it), or "" for a drawer."""
        phrase = step.obj
        if phrase is not None and phrase.noun in ("it", "them") and self._prev_target is not None:
            phrase = self._prev_target
        noun = phrase.noun if phrase is not None else ""
        if step.part or not noun or noun.split()[-1] in ("cabinet", "drawer", "it", "them"):
            return ""
        return noun

    def _again(self, carry: Callable[[], Skill]) -> Skill:
        """Carry once more from a fresh detection, but only after the object slipped out on the way
        (any other refusal would repeat itself)."""
        if not (self.refused and "slipped" in self.refused[-1]):
            raise SkillFailed("not tried: nothing slipped, the same carry would be refused again")
        return (yield from carry())

    def _require_ungrasped(self, q: str) -> None:
        """Bringing an object closer helps only when grasping it failed, not when it was held
        and its destination was out of reach."""
        if self._transport_refused():
            raise SkillFailed(f"not tried: the {q} was held, it is the way to its target that is out of reach")

    def _transport_refused(self) -> bool:
        """Whether a strategy of this step held the object and found no way to its target."""
        return any("transport" in r for r in self.refused[self._step_start :])

    def _resolve(self, phrase: ObjectPhrase | None) -> Skill:
        """``(query, detection)``: a query naming exactly one object — the phrase itself, or
        the look-alike its spatial words select (by its label); the detection is that
        object's when it is the one detected, else ``None``."""
        if phrase is None:
            raise SkillFailed("the instruction names no object here")
        if phrase.noun in ("it", "them") and self._prev_target is not None:
            phrase = self._prev_target  # "stack A on B and place them in the tray": B carries the stack
        words = phrase.noun.split()
        if phrase.selector is None and len(words) > 1 and words[0] in _SIDE_WORDS:
            phrase = ObjectPhrase(" ".join(words[1:]), Selector(words[0]))  # "the left bowl"
        # one phrase names one object all episode, and two phrases two objects: "the left bowl" keeps
        # its object after "the right bowl" was moved next to it, and is never the right bowl
        key = (phrase.noun, repr(phrase.selector))
        if key in self._bound:
            data = yield from skills.detect(self, self._bound[key])
            return self._bound[key], data
        data = yield from skills.detect(self, phrase.noun)
        if phrase.noun not in self.aliases and naming.extra_colours(phrase.noun, sim_data.label(data)):
            # "white mug" grounded on the yellow-and-white one: list the look-alikes and read their colours
            alike = yield from skills.detect(self, words[-1])
            labels = [i["label"] for i in sim_data.instances(alike)] + sim_data.alternatives(alike)
            pick = naming.closest_colours(phrase.noun, [lb for lb in labels if "/" not in lb])
            if pick is not None and pick != sim_data.label(data):
                self.aliases[phrase.noun] = pick
                data = alike if pick == sim_data.label(alike) else (yield from skills.detect(self, pick))
        # a look-alike the arm hides now is where it was last seen
        seen = sim_data.instances(data)
        instances = {i["label"]: i["centroid"] or self.seen.get(i["label"]) for i in seen}
        instances = {k: v for k, v in instances.items() if v is not None}
        if phrase.selector is None or len(instances) <= 1:
            return (sim_data.label(data) if len(instances) > 1 else self.aliases.get(phrase.noun, phrase.noun)), data
        anchors = []
        for a in phrase.selector.anchors:
            ad = yield from skills.detect(self, a)
            point = np.asarray(ad["centroid"], float)
            if phrase.selector.relation == "on":  # on top of it: its top side
                point = np.array([point[0], point[1], float(ad["box"][1][2])])
            anchors.append(point)
        center = None
        if phrase.selector.relation == "center":
            td = yield from skills.detect(self, "table")
            center = np.asarray(td["centroid"], float)
        others = {b for k, b in self._bound.items() if k[0] == phrase.noun}
        free = {k: v for k, v in instances.items() if k not in others} or instances
        label = self._bound[key] = choose_instance(free, phrase.selector, anchors, center, instances)
        return label, (data if label == sim_data.label(data) else None)

    def _resolve_target(self, step: Step) -> Skill:
        t = step.target
        if t is None and step.relation == "on" and step.part != "top" and self._prev_target is not None:
            t = self._prev_target  # "... put the frying pan on it": what the previous step turned on
        cabinet = t is None or t.noun in ("drawer", "cabinet", "wooden cabinet")
        if cabinet and step.relation == "in" and step.part in ("top", "middle", "bottom"):
            return f"{step.part} drawer"  # the drawer (its top is the rim: carried over it, lowered in)
        if cabinet and step.relation == "on" and step.part == "top":
            return "top of the cabinet"  # "... on top of it" after closing a drawer: the cabinet's top
        if t is None:  # "... and put it inside": the drawer opened by the previous step
            return f"inside of the {step.part or self._drawer or 'top'} drawer"
        if step.relation in ("front_of", "right_of", "left_of", "behind"):  # a region of the table beside it
            side = {"front_of": "front", "right_of": "right", "left_of": "left", "behind": "back"}[step.relation]
            anchor, _ = yield from self._resolve(t)  # by its scene name's words: "white mug" is porcelain_mug_1
            words = " ".join(w for w in re.split(r"[_\s]+", anchor) if w and not w.isdigit())
            return f"{side} region of the {words}"  # (the bare label would ground the object itself)
        shelf = t.noun.split()[-1] == "shelf"
        if shelf and step.relation == "under":
            return "bottom region of the shelf"  # the shelf's lower compartment
        if shelf and step.relation == "on":
            return "top side of the shelf" if step.part == "top" else "top region of the shelf"
        if step.relation == "in" and step.part in ("front", "back", "left", "right"):
            return f"inside of the {step.part} compartment of the {t.noun}"  # a caddy's compartment
        if t.noun == "stove" and step.relation == "on":
            return "stove burner"  # the goal region is the cook region round the burner, not the stove's middle
        q, _ = yield from self._resolve(t)
        return q
