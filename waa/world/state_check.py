"""Checking a recorded simulator state against the world it is restored into.

A state comes from a trace (possibly from elsewhere): before a value reaches MuJoCo, every array
must have the length this world's own state has, every number must be finite and every flag a
boolean, so a crafted or damaged state is refused with the field that is wrong instead of being
broadcast into the simulator or raising deep inside it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from waa.world.errors import WorldError


def check_state(state: Any, template: dict[str, Any]) -> None:
    """Refuse ``state`` unless it has ``template``'s keys, array lengths and value kinds.

    Args:
        state: The recorded state (``World.get_state()`` of a trace).
        template: This world's current ``get_state()``: the shapes a state of it has.

    Raises:
        WorldError: Naming the field that is missing, of the wrong length or kind, or not finite.
    """
    if not isinstance(state, dict):
        raise WorldError(f"a simulator state must be a mapping, got {type(state).__name__}")
    for key, like in template.items():
        if key not in state:
            if key == "gripper_action":  # older traces did not keep it
                continue
            raise WorldError(f"the simulator state has no {key!r}")
        value = state[key]
        if isinstance(like, bool):
            if not isinstance(value, bool | np.bool_):
                raise WorldError(f"state {key!r} must be true or false, got {value!r}")
        elif isinstance(like, list):
            try:
                a = np.asarray(value, dtype=np.float64)
            except (TypeError, ValueError):
                raise WorldError(f"state {key!r} must be numbers, got {type(value).__name__}") from None
            if a.shape != np.shape(like):
                raise WorldError(f"state {key!r} has shape {a.shape}; this world's has {np.shape(like)}")
            if not np.isfinite(a).all():
                raise WorldError(f"state {key!r} holds numbers that are not finite")
        elif isinstance(like, int) and (isinstance(value, bool) or not isinstance(value, int | np.integer)):
            raise WorldError(f"state {key!r} must be an integer, got {value!r}")
