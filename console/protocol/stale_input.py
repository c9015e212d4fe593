"""The stale-input rule at work: a participant's action that answers a step no longer current,
comes sooner than its settle time or while paused is dropped and journalled, never raised
(the rule itself is told in `console.protocol.input`)."""

from __future__ import annotations

from console.protocol.core import ProtocolCore
from console.protocol.input import IGNORED_INPUT, TIME_EPS, check_nonnegative
from console.protocol.steps import STATUS_RUNNING


class StaleInputRule(ProtocolCore):
    """The stale-input rule's part of `ExperimentProtocol`."""

    def ignore_input(self, step_id: str | None, action: str, reason: str) -> None:
        """Journal a participant's input that was dropped: for a step that is no longer the
        current one, too soon after its prompt, while paused (or a key a screen held back for
        its settle time). The one place such input goes; it is never raised into the UI.
        """
        if self._closed or self.status != STATUS_RUNNING:
            return  # after the session stopped nothing is due; nothing to keep either
        current = self.next_step()
        self._journal(
            IGNORED_INPUT,
            step_id=step_id,
            action=action,
            reason=reason,
            current=getattr(current, "step_id", None),
            **self._where(),
        )

    def _accept(self, action: str, step_id: str | None, due: str | None, prompt: float) -> bool:
        """The stale-input rule for an answer to the step `due` (None: nothing of this kind is
        due) whose prompt appeared at clock `prompt` (pauses excluded): True to record it."""
        reason = None
        if step_id is not None and step_id != due:
            reason = "stale"
        elif due is None:
            reason = f"no {action} is due"
        elif self.paused:
            reason = "paused"
        elif self._closed or self.status != STATUS_RUNNING:
            reason = f"session {self.status}"
        elif (
            self._measured
            and self._clock() - prompt + TIME_EPS < self.config.protocol.settle_seconds
        ):
            reason = "settle"
        if reason is None:
            return True
        self.ignore_input(step_id, action, reason)
        return False

    def _response_time(self, rt_s: float | None, prompt: float) -> float | None:
        """The response time to store: the front end's, or measured from `prompt`; None when
        the session's participant is simulated (no time was measured)."""
        if rt_s is None:
            if not self._measured:
                return None
            rt_s = self._clock() - prompt
        return check_nonnegative(rt_s, "rt_s")
