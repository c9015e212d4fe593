"""`BehaviourKeeper`: starts the protocol's behaviour request and hands its result back."""

from __future__ import annotations

from typing import Protocol

from console.behaviour.runner import BehaviourRunner
from console.protocol.steps import BehaviourRequest


class TakesBehaviour(Protocol):
    """What the keeper uses of `ExperimentProtocol`."""

    def behaviour_request(self) -> BehaviourRequest | None: ...
    def submit_behaviour(
        self,
        step_id: str,
        features: list[list[float]],
        names: tuple[str, ...],
        partner: dict[str, object],
        cpu_s: float | None = None,
    ) -> bool: ...


class BehaviourKeeper:
    """One request in flight at a time: the one the protocol offers now."""

    def __init__(self, runner: BehaviourRunner) -> None:
        self.runner = runner
        self._running: str | None = None  # step_id of the request started

    def poll(self, protocol: TakesBehaviour, wait: bool = False) -> bool:
        """Start the request due, if not yet started; if its result is in (or `wait`), give it
        to the protocol. True when features were taken in."""
        request = protocol.behaviour_request()
        if request is None:
            return False
        if self._running != request.step_id:
            self.runner.start(request)
            self._running = request.step_id
        result = self.runner.result(wait=wait)
        if result is None:
            return False
        self._running = None
        return protocol.submit_behaviour(
            result.step_id, result.features, result.names, result.partner, result.cpu_s
        )

    def close(self) -> None:
        self.runner.close()
