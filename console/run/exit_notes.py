"""What a front end says when a session's console closes: to the participant, and to the
experimenter's channel."""

from __future__ import annotations

from console.protocol import STATUS_COMPLETE, ExperimentProtocol


def describe_exit(protocol: ExperimentProtocol) -> str:
    """The line the participant's terminal shows when the console closes.

    It reads the same in every condition: no session id or folder, since both name the
    condition (`P07_hmhe_...`), and not even the command's name, which is one condition's. The
    experimenter finds the session on the start screen's session list (enter resumes it), or
    runs `hmhe-console resume DATA/sessions/FOLDER`, the newest folder of the participant;
    `hmhe-console study show` lists each participant's progress. The monitor gets the full line
    (`describe_exit_for_experimenter`)."""
    if protocol.status == STATUS_COMPLETE:
        return "Session complete; everything is saved. Thank you."
    return f"Session saved ({protocol.status}); the experimenter resumes it on the start screen."


def describe_exit_for_experimenter(protocol: ExperimentProtocol) -> str:
    """One line on where the session stands and how to go on, naming the session: for the
    experimenter's channel only (it names the condition)."""
    status = protocol.status
    where = protocol.session_dir
    if status == STATUS_COMPLETE:
        return f"session {protocol.session_id} complete; data in {where}"
    return (
        f"session {protocol.session_id} saved ({status}); "
        f"continue with: hmhe-console resume {where}"
    )
