"""Words a person would use for what the simulator names: how every message names scene things.

The messages a pilot reads (grounding answers, planner refusals, execution reports) end up in
model prompts and SFT data, so they name things the way a person would -- "the akita black
bowl", "the top drawer's handle of the wooden cabinet", "the table", "the left finger" -- and
never by the simulator's body, geom or site names (``akita_black_bowl_2``,
``wooden_cabinet_1/top_drawer_handle``, ``gripper0_leftfinger``). Those names stay in the
feedback's ``data`` under :data:`PRIVILEGED_KEY`, for traces, the scripted expert and analysis.

Look-alikes -- several things of one name, such as two akita black bowls -- are told apart by an
ordinal under one stated rule, :data:`ORDER_RULE`: counted from the left in the NOW view (the
``agentview`` camera the Canvas's NOW panel shows), by where each one's body origin projects.
Grounding and planner feedback both use :class:`SceneNames`, so one scene state gives one
numbering; the ``sim`` grounding backend reads the ordinal back ("the 2nd akita black bowl").
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    import mujoco

#: Key of a feedback's ``data`` (and of nested records in it) that holds simulator-only facts:
#: body, geom and site names and what is keyed by them. Never shown to a pilot.
PRIVILEGED_KEY = "privileged_sim"

#: How look-alikes are numbered, as the messages say it.
ORDER_RULE = "from the left in the NOW view"

#: The camera whose image the NOW panel shows; look-alikes are numbered left to right in it.
ORDER_CAMERA = "agentview"

#: Words a name does not say: colours of the robosuite cubes, what a LIBERO item looks like.
EXTRA_WORDS: dict[str, str] = {
    "cube": "red",  # robosuite lift: one red cube
    "cubea": "red",  # robosuite stack / restack: cube A is red, cube B green
    "cubeb": "green",
    "cookies": "box",
    "cream_cheese": "box",
    "butter": "box",
    "chocolate_pudding": "box",
    "milk": "carton box",
    "orange_juice": "carton box",
    "alphabet_soup": "can",
    "tomato_sauce": "can",
    "ketchup": "bottle",
    "bbq_sauce": "bottle",
    "salad_dressing": "bottle",
    "wine_rack": "rack",
    "flat_stove": "stove",
    "wooden_cabinet": "cabinet",
}

#: Names whose words a person would not say as they stand (the robosuite cubes are told by colour).
SPOKEN: dict[str, str] = {"cube": "red cube", "cubea": "red cube", "cubeb": "green cube"}

_COLOURS = frozenset("red green blue yellow black white orange purple pink brown grey gray silver gold".split())
_CAMEL = re.compile(r"(?<=[a-z])(?=[A-Z])")
_INSTANCE = re.compile(r"_\d+$")
_SKIP = frozenset({"robot", "world", "floor"})
#: Robot bodies (after their ``robot0_`` / ``gripper0_`` / ``mount0_`` prefix) in words.
_ROBOT_PARTS: dict[str, str] = {
    "base": "the arm's base",
    "link0": "the arm's base",
    "right_hand": "the hand",
    "right_gripper": "the gripper",
    "eef": "the gripper",
    "leftfinger": "the left finger",
    "finger_joint1_tip": "the left fingertip",
    "rightfinger": "the right finger",
    "finger_joint2_tip": "the right fingertip",
}
_ROBOT_PREFIXES = ("robot0_", "gripper0_", "mount0_")


def base_name(label: str) -> str:
    """The label without its instance number (``akita_black_bowl_2`` -> ``akita_black_bowl``)."""
    return _INSTANCE.sub("", label)


def ordinal(k: int) -> str:
    """``1st``, ``2nd``, ``3rd``, ``4th`` ... ``11th`` ... ``21st``."""
    suffix = "th" if 10 <= k % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(k % 10, "th")
    return f"{k}{suffix}"


def plural(words: str) -> str:
    """The plural of a noun phrase's last word (``akita black bowl`` -> ``akita black bowls``)."""
    head, _, last = words.rpartition(" ")
    if re.search(r"(s|x|z|ch|sh)$", last):
        last += "es"
    elif re.search(r"[^aeiou]y$", last):
        last = last[:-1] + "ies"
    else:
        last += "s"
    return f"{head} {last}".strip()


def thing_words(label: str) -> str:
    """The words for an object or fixture label, without article or ordinal.

    ``akita_black_bowl_1`` -> ``akita black bowl``, ``cookies_1`` -> ``cookies box``,
    ``cubeB`` -> ``green cube``, any ``..._table`` -> ``table``.
    """
    key = base_name(label).lower()
    if key in SPOKEN:
        return SPOKEN[key]
    if key.endswith("table"):
        return "table"
    words = [w for w in re.split(r"[_\s]+", _CAMEL.sub(" ", base_name(label)).lower()) if w and w != "main"]
    for extra in EXTRA_WORDS.get(key, "").split():
        if extra not in words:
            words = [extra, *words] if extra in _COLOURS else [*words, extra]
    return " ".join(words) or "object"


def part_words(part: str) -> str:
    """A fixture part's name in words: ``top_drawer_handle`` -> ``top drawer's handle``."""
    words = part.replace("_", " ").strip()
    if words.endswith(" handle"):
        return words.removesuffix(" handle") + "'s handle"
    return words


def robot_words(body: str) -> str:
    """A robot body in words: ``robot0_link7`` -> ``the arm's link 7``, ``gripper0_leftfinger`` -> the left finger."""
    if body.startswith("mount0_"):
        return "the robot's stand"
    rest = body
    for prefix in _ROBOT_PREFIXES:
        rest = rest.removeprefix(prefix)
    if rest in _ROBOT_PARTS:
        return _ROBOT_PARTS[rest]
    m = re.fullmatch(r"link(\d+)", rest)
    if m:
        return f"the arm's link {m[1]}"
    return "the robot's " + rest.replace("_", " ")


class SceneNames:
    """Phrases for the labels of one scene, with look-alikes numbered by :data:`ORDER_RULE`.

    Args:
        model: The scene's MuJoCo model.
        labels_by_body: Label of every body (its top-level body's name; ``robot`` for the robot),
            as :attr:`waa.world.sim.SimWorld.geom_labels_by_body`.

    Call :meth:`refresh` with the scene's current ``MjData`` before wording a message: the
    numbering follows where things are now.
    """

    def __init__(self, model: mujoco.MjModel, labels_by_body: Sequence[str]) -> None:
        import mujoco  # here, not at the top: the words above serve grounding types without a simulator

        self._free = int(mujoco.mjtJoint.mjJNT_FREE)
        self._model = model
        roots: dict[str, int] = {}
        for b in range(1, model.nbody):
            label = labels_by_body[b]
            if int(model.body_rootid[b]) == b and label not in _SKIP:
                roots.setdefault(label, b)
        self._roots = roots
        groups: dict[str, list[str]] = {}
        for label in roots:
            groups.setdefault(base_name(label), []).append(label)
        #: Labels sharing a name with another (look-alikes), by their name.
        self.groups = {k: sorted(v) for k, v in groups.items() if len(v) > 1}
        self._cam = int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, ORDER_CAMERA))
        self._ordinals: dict[str, tuple[int, int]] = {}

    # ------------------------------------------------------------------ numbering
    def _position(self, data: mujoco.MjData, body: int) -> NDArray[np.float64]:
        """Where a top-level body is: a loose object's free-joint position (exactly its state, whatever
        the last kinematics pass saw), else its frame origin (a fixture does not move)."""
        m = self._model
        adr, num = int(m.body_jntadr[body]), int(m.body_jntnum[body])
        if num and int(m.jnt_type[adr]) == self._free:
            q = int(m.jnt_qposadr[adr])
            return np.asarray(data.qpos[q : q + 3], dtype=np.float64)
        return np.asarray(data.xpos[body], dtype=np.float64)

    def _key(self, data: mujoco.MjData, label: str) -> tuple[float, float, str]:
        """Left-to-right key in the NOW camera: horizontal then vertical image direction (camera x
        right, y up, looking along -z); the label breaks an exact tie."""
        p = self._position(data, self._roots[label])
        if self._cam < 0:
            return (0.0, 0.0, label)
        R = np.asarray(data.cam_xmat[self._cam], dtype=np.float64).reshape(3, 3)
        x, y, z = R.T @ (p - np.asarray(data.cam_xpos[self._cam], dtype=np.float64))
        depth = max(-float(z), 1e-6)
        return (float(x) / depth, -float(y) / depth, label)

    def refresh(self, data: mujoco.MjData) -> None:
        """Number every group of look-alikes as they stand in ``data``."""
        self._ordinals = {}
        for labels in self.groups.values():
            ranked = sorted(labels, key=lambda lb: self._key(data, lb))
            for k, label in enumerate(ranked, 1):
                self._ordinals[label] = (k, len(ranked))

    def numbered(self, label: str) -> tuple[int, int] | None:
        """``(k, n)``: ``label`` is the k-th of n look-alikes (``None`` when it has none)."""
        return self._ordinals.get(label)

    def lookalike(self, base: str, k: int) -> str | None:
        """The label of the ``k``-th look-alike named ``base`` (``None`` when there is none)."""
        for label in self.groups.get(base, ()):
            if self._ordinals.get(label, (0, 0))[0] == k:
                return label
        return None

    # ------------------------------------------------------------------ phrases
    def thing(self, label: str, numbered: bool = True) -> str:
        """An object or fixture: ``the plate``, or ``the 2nd of 3 akita black bowls from the left in the NOW view``
        (with ``numbered=False`` just ``the akita black bowl``)."""
        words = thing_words(label)
        at = self._ordinals.get(label) if numbered else None
        if at is None:
            return f"the {words}"
        return f"the {ordinal(at[0])} of {at[1]} {plural(words)} {ORDER_RULE}"

    def of(self, label: str, numbered: bool = True) -> str:
        """Any label a message may name: an object or fixture, a fixture part (``fixture/part``), a
        held object (``held <label>``), a robot body, a goal region (without its parent: see :meth:`site`).
        ``numbered=False`` leaves look-alikes unnumbered."""
        if label.startswith("held "):
            return "the held " + thing_words(label.removeprefix("held "))
        if label == "robot":
            return "the robot"
        if label.startswith(_ROBOT_PREFIXES):
            return robot_words(label)
        if "/" in label:
            owner, part = label.split("/", 1)
            return f"the {part_words(part)} of {self.thing(owner, numbered)}"
        if label in self._roots or base_name(label).lower() in SPOKEN or label.endswith("table"):
            return self.thing(label, numbered)
        return "the " + label.replace("_", " ")

    def site(self, label: str, parent: str, parts: Iterable[str] = (), numbered: bool = True) -> str:
        """A goal region (a benchmark site) in words, from its name and the thing it belongs to.

        ``flat_stove_1_cook_region`` -> ``the cook region of the flat stove``;
        ``basket_1_contain_region`` -> ``the inside of the basket``; ``wooden_cabinet_1_top_region``
        (``parts`` holding ``wooden_cabinet_1/top_drawer``) -> ``the inside of the top drawer of the
        wooden cabinet``; ``wooden_cabinet_1_top_side`` -> ``the top side of the wooden cabinet``;
        ``main_table_stove_front_region`` -> ``the stove-front region of the table``.
        """
        owner = self.of(parent, numbered)
        if parent.endswith("table") or not label.startswith(parent + "_"):
            rest = label.split("table_", 1)[1] if "table_" in label else label
        else:
            rest = label.removeprefix(parent + "_")
        if rest.endswith("_side"):
            return f"the {rest.replace('_', ' ')} of {owner}"
        core = rest.removesuffix("_region")
        if core in ("contain", "inside", "in"):
            return f"the inside of {owner}"
        for part in parts:
            name = part.split("/", 1)[1] if "/" in part else part
            if part.startswith(parent + "/") and name.startswith(core + "_") and not name.endswith("_handle"):
                return f"the inside of {self.of(part, numbered)}"
        return f"the {core.replace('_', '-')} region of {owner}"


_ORDINAL_QUERY = re.compile(
    r"\b(?P<k>\d+)\s*(?:st|nd|rd|th)\b(?:\s+of\s+(?:the\s+)?\d+)?",
    re.IGNORECASE,
)
_RULE_QUERY = re.compile(
    r"[\s,(]*(?:counted\s+)?from\s+the\s+left(?:\s+(?:in|of)\s+the\s+now(?:\s+(?:view|panel|camera))?)?[\s)]*",
    re.IGNORECASE,
)


def split_ordinal(query: str) -> tuple[str, int | None]:
    """A query's look-alike ordinal, as messages state it, and the query without it.

    ``"the 2nd of 3 akita black bowls from the left in the NOW view"`` -> ``("the akita black
    bowls", 2)``; ``"2nd akita black bowl"`` -> ``("akita black bowl", 2)``; a query without an
    ordinal comes back unchanged with ``None``.
    """
    m = _ORDINAL_QUERY.search(query)
    if m is None:
        return query, None
    rest = (query[: m.start()] + " " + query[m.end() :]).strip()
    rest = _RULE_QUERY.sub(" ", rest)
    return " ".join(rest.split()), int(m["k"])
