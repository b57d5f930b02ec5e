"""State changes followed over many frames: contacts and supports that must hold, motions that start and stop.

A trace frame is a whole tool call: what the robot touches after it has settled. A replayed
demonstration frame is one control step: contacts flicker while the fingers settle on an object,
a knob turns by a few milliradians per step. Each tracker here keeps the last steady state and
reports a change only once it has held (``SegmentConfig.steady_frames``) or, for motion, once it
has travelled far enough and stopped for ``still_frames``. An event is dated at the transition
where the change began. With the trace thresholds (one frame) every tracker reports what a
frame-to-frame comparison would.
"""

from __future__ import annotations

from waa.skills.demos.types import DemoFrame, PrivilegedObs
from waa.skills.segment_events import SegmentConfig, StateEvent, contact_events, displacement

#: What moves with a closed hand when no ground truth names it.
HAND = "(held object)"


class ContactTracker:
    """What the robot touches, changed once a label has been (or stopped being) touched for ``steady_frames``.

    Args:
        start: What the robot touches in the first frame.
    """

    def __init__(self, start: set[str], cfg: SegmentConfig) -> None:
        self.steady = set(start)
        self.n = cfg.steady_frames
        self.pending: dict[str, tuple[int, int, int, bool]] = {}  # label -> (frames held, i, j, touched on the way)

    def step(self, now: set[str], i: int, j: int, during: set[str]) -> list[StateEvent]:
        """The contacts started or ended, given what the robot touches in frame ``j`` (or on the way to it)."""
        changed = now ^ self.steady
        self.pending = {k: v for k, v in self.pending.items() if k in changed}
        out = []
        for label in sorted(changed):
            held, fi, fj, on_way = self.pending.get(label, (0, i, j, label in during))
            if held + 1 < self.n:
                self.pending[label] = (held + 1, fi, fj, on_way)
                continue
            self.pending.pop(label, None)
            after = self.steady ^ {label}
            out += contact_events(self.steady, after, fi, fj, {label} if on_way else set())
            self.steady = after
        return out


class SupportTracker:
    """What each object rests on, changed once the new supports have held for ``steady_frames`` (privileged)."""

    def __init__(self, start: PrivilegedObs, cfg: SegmentConfig) -> None:
        self.steady = {o: tuple(s) for o, s in start.supports.items()}
        self.n = cfg.steady_frames
        self.pending: dict[str, tuple[tuple[str, ...], int, int, int]] = {}  # obj -> (supports, frames held, i, j)

    def step(self, c: PrivilegedObs, i: int, j: int) -> list[StateEvent]:
        """Support changes seen in frame ``j``."""
        out = []
        for obj in sorted(set(self.steady) & set(c.supports)):
            new, old = tuple(c.supports[obj]), self.steady[obj]
            if new == old:
                self.pending.pop(obj, None)
                continue
            seen, held, fi, fj = self.pending.get(obj, (new, 0, i, j))
            if seen != new:  # a different change than the one pending: it starts over here
                held, fi, fj = 0, i, j
            if held + 1 < self.n:
                self.pending[obj] = (new, held + 1, fi, fj)
                continue
            self.pending.pop(obj, None)
            self.steady[obj] = new
            text = f"{obj}: on {', '.join(old) or 'nothing'} -> on {', '.join(new) or 'nothing'}"
            objects = [obj, *sorted(set(old) ^ set(new))]
            out.append(StateEvent("support_change", fi, fj, objects, True, "simulator contacts", text))
        return out


class ArticulationTracker:
    """A scene joint (knob, drawer slide, door hinge) starting and stopping to move (privileged).

    A joint starts moving when it is farther than ``joint_motion`` from where it last rested, and
    stops after ``still_frames`` transitions that change it by ``joint_still`` or less. Counted over
    physical transitions only, so a knob turned by several pushes is one motion.
    """

    def __init__(self, cfg: SegmentConfig) -> None:
        self.cfg = cfg
        self.rest: dict[str, float] = {}  # joint -> where it last rested
        self.still: dict[str, int] = {}  # moving joint -> still transitions since it last moved

    def step(self, p: PrivilegedObs, c: PrivilegedObs, i: int, j: int) -> list[StateEvent]:
        out = []
        src = "simulator joint positions"
        for name in sorted(set(p.joints) & set(c.joints)):
            rest = self.rest.setdefault(name, p.joints[name])
            if name not in self.still:
                d = c.joints[name] - rest
                if abs(d) > self.cfg.joint_motion:
                    self.still[name] = 0
                    out.append(
                        StateEvent("articulation_start", i, j, [name], True, src, f"{name} starts moving ({d:+.3f})")
                    )
                continue
            if abs(c.joints[name] - p.joints[name]) > self.cfg.joint_still_at:
                self.still[name] = 0
                continue
            self.still[name] += 1
            if self.still[name] >= self.cfg.still_frames:
                del self.still[name]
                self.rest[name] = c.joints[name]
                text = f"{name} stopped at {c.joints[name]:.3f} (moved {c.joints[name] - rest:+.3f} in all)"
                out.append(StateEvent("articulation_stop", i, j, [name], True, src, text))
        return out


class HeldMotionTracker:
    """Held-object motion start / stop, counted over physical transitions only."""

    def __init__(self, cfg: SegmentConfig) -> None:
        self.cfg = cfg
        self.moving: dict[str, int] = {}  # object -> still transitions seen since it last moved

    def step(self, p: DemoFrame, c: DemoFrame, held: set[str]) -> list[StateEvent]:
        out = []
        for obj in sorted(held):
            d = displacement(p, c, None if obj == HAND else obj)
            if d is None:
                continue
            priv = obj != HAND
            objects = [obj] if priv else []
            src = "simulator object poses" if priv else "end-effector motion with the gripper closed"
            if d > self.cfg.motion_m:
                if obj not in self.moving:
                    text = f"moved {d * 100:.1f} cm"
                    out.append(StateEvent("held_motion_start", p.index, c.index, objects, priv, src, text))
                self.moving[obj] = 0
            elif obj in self.moving:
                self.moving[obj] += 1
                if self.moving[obj] >= self.cfg.still_frames:
                    del self.moving[obj]
                    out.append(StateEvent("held_motion_stop", p.index, c.index, objects, priv, src, "came to rest"))
        for obj in sorted(set(self.moving) - held):
            del self.moving[obj]
            priv = obj != HAND
            objects = [obj] if priv else []
            text = "stopped moving with the hand: released"
            out.append(StateEvent("held_motion_stop", p.index, c.index, objects, priv, "no longer held", text))
        return out
