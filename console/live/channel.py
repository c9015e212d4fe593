"""The experimenter's channel into a running session: an owner-only Unix socket in its folder.

The session (the console; `ControlChannel`) listens on `SESSION/control.sock`, made 0600 inside
the 0700 session folder, and also checks each caller's uid (SO_PEERCRED): only the user who owns
the session can act on it. The monitor (`send_action`) connects, writes one JSON line
`{"action": ..., "reason": ...}` and reads one JSON line back `{"ok": bool, "message": str}`.
The session polls from its frame timer (`poll()`, non-blocking), so an action takes effect at
the next frame and the reply comes within one.

A session that is not running has no listener: `send_action` then refuses in one line. The
socket is bound through `/proc/self/fd/N/` of the open folder, so a deep session folder does not
hit the 108-byte limit of socket paths.
"""

from __future__ import annotations

import json
import os
import socket
import struct
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from console.errors import ConsoleError

SOCKET_FILE = "control.sock"
ACTIONS = ("pause", "resume", "abort", "retract")
_MAX_REQUEST = 4096


@contextmanager
def _short_path(folder: Path) -> Iterator[str]:
    """The socket's path through an open descriptor of its folder (short whatever the folder)."""
    fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    try:
        yield f"/proc/self/fd/{fd}/{SOCKET_FILE}"
    finally:
        os.close(fd)


@dataclass
class Request:
    """One experimenter action waiting for the session's answer (`reply`)."""

    action: str
    reason: str
    conn: socket.socket = field(repr=False)

    def reply(self, ok: bool, message: str) -> None:
        try:
            self.conn.sendall((json.dumps({"ok": ok, "message": message}) + "\n").encode())
        except OSError:
            pass  # the monitor gave up waiting; the action is journalled all the same
        finally:
            self.conn.close()


class ControlChannel:
    """The listening end, owned by the running session."""

    def __init__(self, session_dir: str | Path) -> None:
        self.folder = Path(session_dir)
        self.path = self.folder / SOCKET_FILE
        self.path.unlink(missing_ok=True)  # left by a session that crashed
        self._sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        try:
            with _short_path(self.folder) as short:
                self._sock.bind(short)
            os.chmod(self.path, 0o600)
            self._sock.listen(4)
            self._sock.setblocking(False)
        except OSError:
            self._sock.close()
            raise

    def poll(self) -> list[Request]:
        """Requests that arrived since the last poll (never blocks for more than ~0.1 s)."""
        out: list[Request] = []
        while True:
            try:
                conn, _ = self._sock.accept()
            except (BlockingIOError, InterruptedError):
                return out
            except OSError:
                return out
            request = _read_request(conn)
            if request is not None:
                out.append(request)

    def close(self) -> None:
        self._sock.close()
        self.path.unlink(missing_ok=True)


def _peer_uid(conn: socket.socket) -> int:
    creds = conn.getsockopt(socket.SOL_SOCKET, socket.SO_PEERCRED, struct.calcsize("3i"))
    uid: int = struct.unpack("3i", creds)[1]
    return uid


def _read_request(conn: socket.socket) -> Request | None:
    conn.settimeout(0.1)
    try:
        if _peer_uid(conn) != os.getuid():
            _answer(conn, False, "only the session's owner may act on it")
            return None
        data = b""
        while not data.endswith(b"\n") and len(data) < _MAX_REQUEST:
            chunk = conn.recv(_MAX_REQUEST)
            if not chunk:
                break
            data += chunk
        message = json.loads(data.decode("utf-8"))
        action, reason = str(message["action"]), str(message.get("reason", "")).strip()
    except (OSError, ValueError, KeyError, TypeError):
        _answer(conn, False, "unreadable request")
        return None
    if action not in ACTIONS:
        _answer(conn, False, f"unknown action {action!r} (one of: {', '.join(ACTIONS)})")
        return None
    return Request(action, reason, conn)


def _answer(conn: socket.socket, ok: bool, message: str) -> None:
    Request("", "", conn).reply(ok, message)


def send_action(session_dir: str | Path, action: str, reason: str, timeout_s: float = 5.0) -> str:
    """Ask the session in SESSION_DIR to do ACTION; its answer, or a one-line ConsoleError."""
    folder = Path(session_dir)
    name = folder.name
    if action not in ACTIONS:
        raise ConsoleError(f"unknown action {action!r} (one of: {', '.join(ACTIONS)})")
    if not (folder / SOCKET_FILE).exists():
        raise ConsoleError(f"session {name} is not running: {action} refused")
    sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    sock.settimeout(timeout_s)
    try:
        with _short_path(folder) as short:
            sock.connect(short)
        sock.sendall((json.dumps({"action": action, "reason": reason}) + "\n").encode())
        data = b""
        while not data.endswith(b"\n"):
            chunk = sock.recv(_MAX_REQUEST)
            if not chunk:
                break
            data += chunk
    except (ConnectionRefusedError, FileNotFoundError):
        raise ConsoleError(f"session {name} is not running: {action} refused") from None
    except TimeoutError:
        raise ConsoleError(f"session {name} did not answer within {timeout_s:g} s") from None
    except OSError as exc:
        raise ConsoleError(f"session {name}: {exc.strerror or exc}") from None
    finally:
        sock.close()
    try:
        answer: dict[str, Any] = json.loads(data.decode("utf-8"))
    except ValueError:
        raise ConsoleError(f"session {name} gave no answer to {action}") from None
    if not answer.get("ok"):
        raise ConsoleError(f"session {name} refused {action}: {answer.get('message', '')}")
    return str(answer.get("message", "done"))
