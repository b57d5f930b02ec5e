"""A harness session's state at the start of a turn, saved beside the simulator state for branching.

The simulator state (``World.get_state``) restores the physical scene; this restores what the
pilot could refer to and what shapes the next Canvas: the references registry (regions, points,
grasp seeds — and the pending action as a recipe, re-planned on restore because a plan belongs
to a live planner), the Contact-view memory (the stability term of eq. 2), the focus the views
centre on and the last drag's arrow. Pickled, and read back with an unpickler that only builds numpy arrays and
``waa`` classes — a trace folder from elsewhere cannot run code through it.
"""

from __future__ import annotations

import copy
import io
import pickle
from dataclasses import dataclass
from typing import Any

import numpy as np

_NUMPY_FUNCS = {
    ("numpy.core.multiarray", "_reconstruct"),
    ("numpy._core.multiarray", "_reconstruct"),
    ("numpy.core.multiarray", "scalar"),
    ("numpy._core.multiarray", "scalar"),
    ("numpy.core.numeric", "_frombuffer"),
    ("numpy._core.numeric", "_frombuffer"),
    ("numpy", "dtype"),
    ("numpy", "ndarray"),
    ("copyreg", "_reconstructor"),
    ("builtins", "object"),
    ("builtins", "set"),
    ("builtins", "frozenset"),
    ("builtins", "slice"),
    ("builtins", "complex"),
    ("_codecs", "encode"),
}


#: Control-context fields of a skill consultation kept across a branch.
_SKILL_STATE = ("active_skill", "skill_guidance", "skill_guidance_turn", "skill_guidance_expired")


class SessionSnapshotError(ValueError):
    """A session snapshot that cannot be read (corrupt, or holding something other than harness data)."""


@dataclass
class ActionRecipe:
    """What re-creates a pending action on the restored state (its plan is made again)."""

    position: np.ndarray
    quat_xyzw: np.ndarray
    approach_distance: float
    allowed_contacts: tuple[str, ...]


class _Unpickler(pickle.Unpickler):
    def find_class(self, module: str, name: str) -> Any:
        if (module, name) in _NUMPY_FUNCS or (module.startswith("numpy") and name.endswith("DType")):
            return super().find_class(module, name)
        if module == "waa" or module.startswith("waa."):
            obj = super().find_class(module, name)
            if isinstance(obj, type):
                return obj
        raise SessionSnapshotError(f"a session snapshot may not hold {module}.{name}")


def save_session(h: Any) -> bytes:
    """The session state of harness ``h`` as bytes (see the module docstring)."""
    refs = copy.copy(h.references)
    refs._refs = {}
    for rid, ref in h.references._refs.items():
        ref = copy.copy(ref)
        if ref.kind == "action":
            p = ref.payload
            ref.payload = ActionRecipe(
                np.array(p.position), np.array(p.quat_xyzw), float(p.approach_distance), tuple(p.allowed_contacts)
            )
        refs._refs[rid] = ref
    state = {
        "references": refs,
        "focus_point": h.focus_point,
        "focus_points": h.focus_points,
        "grasp_target": h.grasp_target,
        "previous_views": h.workspace.previous_views,
        # the skill text and guidance the pilot was shown (guidance still expires at the next physical operation)
        "skill": {k: getattr(h.control, k, None) for k in _SKILL_STATE},
    }
    return pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)


def restore_session(h: Any, data: bytes) -> None:
    """Put a saved session into harness ``h`` (its world already restored to the same turn).

    Raises:
        SessionSnapshotError: If ``data`` is not a harness session snapshot.
    """
    try:
        state = _Unpickler(io.BytesIO(data)).load()
    except SessionSnapshotError:
        raise
    except Exception as e:
        raise SessionSnapshotError(f"the session snapshot does not load: {type(e).__name__}: {e}") from None
    refs = state["references"]
    for ref in refs._refs.values():
        if ref.kind == "action" and isinstance(ref.payload, ActionRecipe):
            r = ref.payload
            ref.payload = h.motion.propose(r.position, r.quat_xyzw, r.approach_distance, r.allowed_contacts)
    h.references = refs
    h.control.references = refs
    h.focus_point, h.focus_points = state["focus_point"], state["focus_points"]
    h.grasp_target = state["grasp_target"]
    h.workspace.previous_views = state["previous_views"]
    h.last_arrow = state.get("last_arrow")
    for k, v in state.get("skill", {}).items():  # older snapshots have none
        if k in _SKILL_STATE:
            setattr(h.control, k, v)
