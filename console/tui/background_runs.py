"""The live console's background behaviour runs: started as soon as the protocol offers them,
in a separate low-priority process, and handed back between frames."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from console.behaviour.keeper import BehaviourKeeper
from console.behaviour.runner import BehaviourRunner, ProcessRunner
from console.protocol import BehaviourWait, ExperimentProtocol

# Looks per second at the background process (each look may list the telemetry folder).
POLLS_PER_SECOND = 4.0


@dataclass(frozen=True)
class GenerationSoFar:
    """A generation whose end waits for background runs, as the transition screen reads it."""

    generation: int
    ratings: tuple[float, ...]


class BackgroundRuns:
    """Polls a `BehaviourKeeper` for one session (nothing to do for a session that needs no
    behaviour features: plain IEC, the paper's HMHE)."""

    def __init__(
        self,
        protocol: ExperimentProtocol,
        clock: Callable[[], float],
        make_runner: Callable[[], BehaviourRunner] = ProcessRunner,
    ) -> None:
        self.protocol = protocol
        self.clock = clock
        needed = protocol.condition == "hmhe" and protocol.config.evolution.uses_behaviour
        self.keeper = BehaviourKeeper(make_runner()) if needed else None
        self._next_poll = 0.0

    def poll(self) -> bool:
        """Start or collect the runs due (at most POLLS_PER_SECOND); True when features were
        taken in by the protocol now."""
        if self.keeper is None or self.protocol.status != "running":
            return False
        now = self.clock()
        if now < self._next_poll:
            return False
        self._next_poll = now + 1.0 / POLLS_PER_SECOND
        return self.keeper.poll(self.protocol)

    def close(self) -> None:
        if self.keeper is not None:
            self.keeper.close()


def waiting_record(protocol: ExperimentProtocol, step: BehaviourWait) -> Any:
    """What the between-generations screen reports while background runs are awaited: the
    generation whose end waits for them, or (a first trial waits) the generation told before."""
    if step.ending or not protocol.history:
        return GenerationSoFar(step.generation, tuple(protocol.state.ratings))
    return protocol.history[-1]


def transition_record(protocol: ExperimentProtocol, generation_before: int) -> Any:
    """What the between-generations screen reports after a rating, or None when no
    generation ended: the record of the generation just told, or the generation whose end
    waits for its background runs (both read alike)."""
    if protocol.generation != generation_before and protocol.history:
        return protocol.history[-1]
    step = protocol.next_step()
    if isinstance(step, BehaviourWait) and step.ending:
        return waiting_record(protocol, step)
    return None
