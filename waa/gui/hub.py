"""The connected pages: one controlling client, any number of read-only watchers.

Messages reach every page through its own outgoing queue, so a slow page never holds up the
episode thread: :meth:`Hub.broadcast` may be called from any thread. The first page to
connect controls; when it leaves, the longest-connected watcher controls (a page may also ask,
``take_control``, whenever nobody controls).
"""

from __future__ import annotations

import asyncio
import itertools
from dataclasses import dataclass, field
from typing import Any

from waa.gui.errors import NotControllerError

Message = dict[str, Any] | bytes


@dataclass
class Client:
    """One connected page."""

    id: int
    queue: asyncio.Queue = field(default_factory=asyncio.Queue)


class Hub:
    """Clients, who controls, and fan-out of messages (see the module docstring)."""

    def __init__(self) -> None:
        self.clients: dict[int, Client] = {}
        self.controller: int | None = None
        self.loop: asyncio.AbstractEventLoop | None = None
        self._ids = itertools.count(1)
        #: The latest view message and its Canvas frame, sent to every page that joins.
        self.latest: tuple[dict[str, Any], bytes] | None = None

    def join(self) -> Client:
        """A new page (it controls when nobody does)."""
        self.loop = asyncio.get_running_loop()
        c = Client(next(self._ids))
        self.clients[c.id] = c
        if self.controller is None:
            self.controller = c.id
        return c

    def leave(self, client: Client) -> None:
        self.clients.pop(client.id, None)
        if self.controller == client.id:  # the longest-connected watcher takes over
            self.controller = min(self.clients) if self.clients else None
            self._send_roles()

    def take_control(self, client: Client) -> bool:
        """Give control to ``client`` if nobody holds it; answers whether it controls now."""
        if self.controller is None:
            self.controller = client.id
            self._send_roles()
        return self.controller == client.id

    def require_control(self, client: Client) -> None:
        """Raises:
        NotControllerError: When ``client`` only watches.
        """
        if self.controller != client.id:
            raise NotControllerError("this page only watches: another page controls the episode")

    def role(self, client: Client) -> str:
        return "control" if self.controller == client.id else "watch"

    def _send_roles(self) -> None:
        for c in self.clients.values():
            c.queue.put_nowait({"type": "role", "role": self.role(c), "client": c.id})

    def send(self, client: Client, msg: Message) -> None:
        client.queue.put_nowait(msg)

    def _fanout(self, msgs: tuple[Message, ...]) -> None:
        for c in list(self.clients.values()):
            for m in msgs:
                c.queue.put_nowait(m)

    def broadcast(self, *msgs: Message) -> None:
        """Send to every page, from any thread (dropped when no page has ever connected)."""
        if self.loop is None or self.loop.is_closed():
            return
        try:
            running = asyncio.get_running_loop()
        except RuntimeError:
            running = None
        if running is self.loop:
            self._fanout(msgs)
        else:
            self.loop.call_soon_threadsafe(self._fanout, msgs)
