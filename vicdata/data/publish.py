"""Putting a finished dataset in place without ever exposing a half-written one."""
from __future__ import annotations

import os
import shutil
from pathlib import Path


def staging_dir(out: Path) -> Path:
    """Where a dataset bound for ``out`` is built: a hidden sibling, ``.<name>.partial``."""
    return out.parent / f".{out.name}.partial"


def publish(final: Path, out: Path) -> None:
    """Move the complete dataset ``final`` to ``out``, replacing what is there. The old output
    is moved aside first and deleted last, so ``out`` never holds a partial dataset."""
    old = out.parent / f".{out.name}.old"
    if old.exists():
        shutil.rmtree(old)
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.exists():
        os.replace(out, old)
    os.replace(final, out)
    shutil.rmtree(old, ignore_errors=True)
