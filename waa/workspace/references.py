"""The references registry: ids of regions, points, grasp seeds and actions the pilot can name.

Every id carries its kind in its prefix and a number unique across kinds (``region_1``,
``point_2``, ``seed_3``, ``action_4``), so an id can never be mistaken for one of another kind.
Each record remembers the *epoch* it was made in: a counter the harness advances after every
physical operation. A kind's records expire once they are older than that kind's allowed age
(by default an action expires as soon as the robot moves, because its plan starts at the old
configuration). A refused id always comes with the reason and what to do instead.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any, Literal

RefKind = Literal["region", "point", "seed", "action"]
RefStatus = Literal["valid", "expired", "discarded", "superseded", "executed"]

#: Readable name of each kind and the tools that make it.
KIND_INFO: dict[str, tuple[str, str]] = {
    "region": ("region", "detect_region"),
    "point": ("point", "locate_point"),
    "seed": ("grasp seed", "propose_grasps"),
    "action": ("action", "preview_pose / preview_grasp / imagine_action"),
}

#: Extra advice when one kind is given where another is needed.
_CONVERSIONS = {
    ("seed", "action"): "turn it into an action with preview_grasp(seed_id=...) first",
    ("point", "action"): "make an action from it with preview_pose(point_id=..., offset_xyz_m=[...]) first",
    ("region", "point"): "get a point inside it with locate_point(query=..., within_region_id=...)",
    ("region", "seed"): "get grasp seeds for it with propose_grasps(region_id=...)",
    ("seed", "region"): "propose_grasps takes the region the seed came from",
}

_ID_RE = re.compile(r"^(region|point|seed|action)_(\d+)$")


class ReferenceRefused(LookupError):
    """An id that cannot be used for the requested purpose; the message says why and what to do."""


@dataclass
class Reference:
    """One workspace record the pilot can name.

    Attributes:
        id: ``<kind>_<n>``.
        kind: ``region``, ``point``, ``seed`` or ``action``.
        payload: What the producing tool stored (points, a pose, a plan); never sent to the model.
        label: Short description shown in the control context.
        epoch: Epoch (physical-operation count) at creation.
        parent: Id it was derived from (an action from a seed), if any.
        turn: Turn at creation, if known.
        status: ``valid`` or why it is no longer usable.
        status_note: Detail of the status (which action superseded it, at which epoch it expired).
    """

    id: str
    kind: str
    payload: Any
    label: str
    epoch: int
    parent: str | None = None
    turn: int | None = None
    status: RefStatus = "valid"
    status_note: str = ""

    def summary(self) -> dict[str, Any]:
        """JSON-able record without the payload (for traces and the control context)."""
        return {
            "id": self.id,
            "kind": self.kind,
            "label": self.label,
            "epoch": self.epoch,
            "parent": self.parent,
            "turn": self.turn,
            "status": self.status,
            "status_note": self.status_note,
        }


@dataclass(frozen=True)
class ReferencesConfig:
    """Lifetimes of references.

    Attributes:
        max_age: Per kind, how many epochs (physical operations) a record stays valid; ``None``
            keeps it until discarded. Default: actions expire at the next physical operation,
            regions, points and seeds stay (re-detect when the scene has visibly changed).
        single_pending_action: A new action supersedes the previous valid ones, so there is at most
            one PENDING ACTION.
    """

    max_age: dict[str, int | None] = field(
        default_factory=lambda: {"region": None, "point": None, "seed": None, "action": 0}
    )
    single_pending_action: bool = True

    def __post_init__(self) -> None:
        unknown = set(self.max_age) - set(KIND_INFO)
        if unknown:
            raise ValueError(f"max_age has unknown kinds {sorted(unknown)}; kinds are {sorted(KIND_INFO)}")
        for kind, age in self.max_age.items():
            if age is not None and age < 0:
                raise ValueError(f"max_age[{kind!r}] must be >= 0 or None, got {age}")


class References:
    """The registry of one episode."""

    def __init__(self, config: ReferencesConfig | None = None) -> None:
        self.config = config or ReferencesConfig()
        self.epoch = 0
        self._next = 1
        self._refs: dict[str, Reference] = {}

    def add(
        self, kind: RefKind, payload: Any, label: str = "", parent: str | None = None, turn: int | None = None
    ) -> Reference:
        """Register a new record and return it (its ``id`` is what the pilot sees)."""
        if kind not in KIND_INFO:
            raise ValueError(f"unknown reference kind {kind!r}; kinds are {sorted(KIND_INFO)}")
        ref = Reference(f"{kind}_{self._next}", kind, payload, label, self.epoch, parent, turn)
        self._next += 1
        if kind == "action" and self.config.single_pending_action:
            for old in self.valid("action"):
                old.status, old.status_note = "superseded", ref.id
        self._refs[ref.id] = ref
        return ref

    def advance(self) -> int:
        """Start a new epoch (call after every physical operation); expire what is now too old."""
        self.epoch += 1
        for ref in self._refs.values():
            age = self.config.max_age.get(ref.kind)
            if ref.status == "valid" and age is not None and self.epoch - ref.epoch > age:
                ref.status, ref.status_note = "expired", f"made at operation {ref.epoch}, now {self.epoch}"
        return self.epoch

    def discard(self, ref_id: str, kind: RefKind = "action", note: str = "discarded") -> Reference:
        """Mark a valid record discarded (``discard_action``).

        Raises:
            ReferenceRefused: If ``ref_id`` is not a valid record.
        """
        ref = self.get(ref_id, kind, "discard_action")
        ref.status, ref.status_note = "discarded", note
        return ref

    def mark_executed(self, ref_id: str) -> Reference:
        """Mark an action as carried out, so it is not executed twice."""
        ref = self.get(ref_id, "action", "execute_action")
        ref.status, ref.status_note = "executed", f"at operation {self.epoch}"
        return ref

    def get(self, ref_id: str, kind: str, tool: str = "this tool") -> Reference:
        """The valid record ``ref_id`` of ``kind``.

        Raises:
            ReferenceRefused: With the reason (malformed, wrong kind, unknown, expired, ...) and advice.
        """
        reason = self.refusal(ref_id, kind, tool)
        if reason:
            raise ReferenceRefused(reason)
        return self._refs[ref_id.strip().lower()]

    def refusal(self, ref_id: str, kind: str, tool: str = "this tool") -> str | None:
        """``None`` if ``ref_id`` is a valid record of ``kind``, else the reason in pilot-facing words."""
        want, makers = KIND_INFO[kind]
        norm = ref_id.strip().lower() if isinstance(ref_id, str) else ""
        have = self._kind_of(norm)
        if have is None:
            return f"{ref_id!r} is not a reference id; {tool} needs {_article(want)} {want} id like {kind}_4. " + (
                self._valid_text(kind)
            )
        if have != kind:
            given = KIND_INFO[have][0]
            advice = _CONVERSIONS.get((have, kind), f"{want} ids come from {makers}")
            return f"{norm} is {_article(given)} {given}, but {tool} needs {_article(want)} {want} id; {advice}."
        ref = self._refs.get(norm)
        if ref is None:
            return f"{norm} does not exist. " + self._valid_text(kind)
        if ref.status == "valid":
            return None
        why = {
            "expired": f"has expired: it was made before the robot moved ({ref.status_note})",
            "discarded": "was discarded",
            "superseded": f"was replaced by {ref.status_note} (only the latest proposal is pending)",
            "executed": f"was already executed ({ref.status_note})",
        }[ref.status]
        return f"{norm} {why}. " + self._valid_text(kind)

    def valid(self, kind: str | None = None) -> list[Reference]:
        """Valid records, oldest first, optionally of one kind."""
        return [r for r in self._refs.values() if r.status == "valid" and (kind is None or r.kind == kind)]

    def pending_action(self) -> Reference | None:
        """The newest valid action, if any."""
        actions = self.valid("action")
        return actions[-1] if actions else None

    @property
    def next_id(self) -> int:
        """The number the next record will get."""
        return self._next

    def records(self) -> list[Reference]:
        """Every record, valid or not, oldest first."""
        return list(self._refs.values())

    def restore(self, epoch: int, next_id: int, records: list[Reference]) -> None:
        """Replace the registry's content (a branch restoring a recorded session)."""
        self.epoch, self._next = epoch, next_id
        self._refs = {r.id: r for r in records}

    def __contains__(self, ref_id: object) -> bool:
        return ref_id in self._refs

    def snapshot(self, include_invalid: bool = False) -> dict[str, Any]:
        """JSON-able state (no payloads): the epoch and the valid records (or all of them)."""
        refs = self._refs.values() if include_invalid else self.valid()
        return {"epoch": self.epoch, "references": [r.summary() for r in refs]}

    def _kind_of(self, ref_id: str) -> str | None:
        m = _ID_RE.match(ref_id.strip().lower()) if isinstance(ref_id, str) else None
        return m.group(1) if m else None

    def _valid_text(self, kind: str) -> str:
        want, makers = KIND_INFO[kind]
        ids = [r.id for r in self.valid(kind)]
        if ids:
            return f"Valid {want} ids: {', '.join(ids)}."
        return f"There is no valid {want} now; make one with {makers}."


def _article(word: str) -> str:
    return "an" if word[0] in "aeiou" else "a"
