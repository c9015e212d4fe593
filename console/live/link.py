"""A running session's side of the monitor: it publishes its status and serves the channel.

`SessionLink` belongs to the front end running the session (the console app): the front end
calls `serve()` from its frame timer, which publishes the status file when due and returns the
experimenter's requests that arrived; the front end performs each and replies. The front end
tells the link of the participant's input (`note_input`) and of each rating (`note_rating`), so
the monitor can show the idle time and the last rating.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from console.live.channel import ControlChannel, Request
from console.live.status import StatusPublisher, protocol_status, snapshot_to_dict


class SessionLink:
    """Status file and control channel of one running session."""

    def __init__(
        self, protocol: Any, clock: Callable[[], float], wall_clock: Callable[[], float]
    ) -> None:
        self.protocol = protocol
        self.wall_clock = wall_clock
        self.publisher = StatusPublisher(protocol.session_dir, clock, wall_clock)
        self.channel: ControlChannel | None
        try:
            self.channel = ControlChannel(protocol.session_dir)
        except OSError:
            self.channel = None  # the session runs on; the monitor says it refuses actions
        self.last_input_at = wall_clock()
        self.last_rating: dict[str, Any] | None = None

    def note_input(self) -> None:
        self.last_input_at = self.wall_clock()

    def note_rating(self, generation: int, trial: int, value: float) -> None:
        self.last_rating = {
            "generation": generation,
            "trial": trial,
            "value": float(value),
            "at": self.wall_clock(),
        }

    def serve(self, snapshot: Any = None, *, force: bool = False) -> list[Request]:
        """Publish the status if due (or `force`d), then the requests waiting on the channel."""
        if force or self.publisher.due():
            self.publish(snapshot, force=True)
        return self.channel.poll() if self.channel is not None else []

    def publish(self, snapshot: Any = None, *, force: bool = False) -> None:
        fields = protocol_status(self.protocol)
        fields.update(
            last_input_at=self.last_input_at,
            last_rating=self.last_rating,
            channel=self.channel is not None,
            arena=snapshot_to_dict(snapshot) if snapshot is not None else None,
            world=self.protocol.meta.get("config", {}).get("world", {}),
        )
        self.publisher.publish(fields, force=force)

    def close(self) -> None:
        """Stop listening and publish the final state (the session is closed by then)."""
        if self.channel is not None:
            self.channel.close()
            self.channel = None
        self.publish(force=True)
