"""The harness: one episode's workspace with every tool bound to the rooms below it.

:class:`Harness` owns the world's motion backend, the visual workspace, the grounding
backend, the references and the control context, and answers tool calls through the
registries of :mod:`waa.tools`. Pilots (``waa.agents``) only ever talk to it.
"""

from waa.harness.config import HarnessConfig
from waa.harness.session import Harness

__all__ = ["Harness", "HarnessConfig"]
