"""Kept for one release, for labs' scripts: `console.headless` is now `console.run.headless`.

Every name is looked up there on first use (PEP 562), so importing this module costs nothing
and imports nothing of its own. New code imports `console.run.headless`.
"""

from __future__ import annotations

import importlib
from typing import Any

_TARGET = "console.run.headless"


def __getattr__(name: str) -> Any:
    return getattr(importlib.import_module(_TARGET), name)
