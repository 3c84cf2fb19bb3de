"""Where vicdata keeps what it writes: ``$VICDATA_HOME`` (default ``~/.cache/vicdata``) — the
generated catalogue datasets under ``datasets/``, the provenance registry under ``provenance/``."""
from __future__ import annotations

import os
from pathlib import Path


def vicdata_home() -> Path:
    return Path(os.environ.get("VICDATA_HOME", Path.home() / ".cache" / "vicdata"))
