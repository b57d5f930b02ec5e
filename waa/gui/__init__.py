"""The Canvas-GUI: a person pilots, teaches, branches and takes over with the agent's own tools.

``waa gui TASK`` serves one page (plain HTML/JS, :mod:`waa.gui.server`) that shows the live
Canvas, offers the tools generated from their definitions, and sends the person's calls to a
:class:`waa.agents.human.HumanPilot` inside an ordinary episode, so a human episode is a trace
like any other. Access needs the random token printed with the URL (:mod:`waa.gui.auth`).
"""

from waa.gui.errors import GuiError

__all__ = ["GuiError"]
