"""Test-only pilots, imported into eval workers with ``--pilot-module tests.eval.faulty_pilots``.

``faulty`` plays like the scripted pilot except on instructions containing ``crash_on`` (the
worker process kills itself with SIGSEGV, as a crashed simulator would) or ``hang_on`` (it
never answers, as a hung renderer or endpoint would).
"""

from __future__ import annotations

import os
import signal
import threading

from waa.agents.pilot import PilotAction, PilotView, register_pilot
from waa.agents.scripted.pilot import ScriptedPilot


@register_pilot("faulty")
class FaultyPilot(ScriptedPilot):
    """Scripted, except for a segfault or a hang on chosen instructions."""

    def __init__(self, crash_on: str = "", hang_on: str = "", pid_file: str = "") -> None:
        super().__init__()
        self.crash_on = crash_on
        self.hang_on = hang_on
        self.pid_file = pid_file  # where a hanging pilot writes its process id (the test checks it is killed)

    def act(self, view: PilotView) -> PilotAction:
        if self.crash_on and self.crash_on in view.instruction:
            os.kill(os.getpid(), signal.SIGSEGV)
        if self.hang_on and self.hang_on in view.instruction:
            if self.pid_file:
                with open(self.pid_file, "w") as f:
                    f.write(str(os.getpid()))
            threading.Event().wait()  # never set: no answer until the watchdog kills the process
        return super().act(view)
