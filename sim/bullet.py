"""pybullet, imported without the banner its C module prints on stderr.

The banner would tear a full-screen terminal UI and litter every headless worker's output, so the
import runs with file descriptor 2 pointed at /dev/null (C's stderr is unbuffered, so nothing is
left to leak out once the descriptor comes back).
"""

from __future__ import annotations

import contextlib
import os
import sys
from types import ModuleType, TracebackType
from typing import Self


def _import_quietly() -> ModuleType:
    if "pybullet" in sys.modules:
        return sys.modules["pybullet"]
    fd = 2  # the descriptor itself: sys.stderr may be replaced (pytest capture, a widget)
    sys.stderr.flush()
    saved = os.dup(fd)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
        import pybullet
    finally:
        os.dup2(saved, fd)
        os.close(saved)
        os.close(devnull)
    module: ModuleType = pybullet
    return module


pybullet = _import_quietly()


class OwnedClient:
    """Owns one pybullet DIRECT client (`self._client`, set by the subclass): `client`, `close()`
    and the context manager, shared by `sim.World` and `sim.camera.HeadCamera`."""

    _client: int | None = None
    _what = "the pybullet client"

    @property
    def client(self) -> int:
        if self._client is None:
            raise RuntimeError(f"{self._what} is closed")
        return self._client

    def close(self) -> None:
        if self._client is not None:
            pybullet.disconnect(physicsClientId=self._client)
            self._client = None

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    def __del__(self) -> None:
        # At interpreter shutdown pybullet may already be gone.
        with contextlib.suppress(Exception):
            self.close()
