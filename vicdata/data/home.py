"""Where vicdata keeps what it writes and finds what it ships.

* ``$VICDATA_HOME`` (default ``~/.cache/vicdata``): the generated catalogue datasets under
  ``datasets/``, the provenance registry under ``provenance/``, caches under ``cache/``.
* ``$VICDATA_MODELS`` (default the ``models/`` folder beside the package): the shipped models,
  resolvable by name from any directory (``--policy bc-force-all``).
"""
from __future__ import annotations

import os
from pathlib import Path


def vicdata_home() -> Path:
    return Path(os.environ.get("VICDATA_HOME", Path.home() / ".cache" / "vicdata"))


def models_dir() -> Path:
    """The shipped models: ``$VICDATA_MODELS`` or the ``models/`` folder beside the package."""
    env = os.environ.get("VICDATA_MODELS")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "models"


def named_folders(root: Path, marker: str) -> dict[str, Path]:
    """The folders of ``root`` that hold a file ``marker``, by name (none if ``root`` is missing):
    the dataset catalogue (``recipe.yaml``) and the shipped models (``config.json``)."""
    if not root.is_dir():
        return {}
    return {p.name: p for p in sorted(root.iterdir()) if (p / marker).is_file()}


def shipped_models() -> dict[str, Path]:
    """Shipped model directories by name (a folder of :func:`models_dir` with a ``config.json``)."""
    return named_folders(models_dir(), "config.json")


def resolve_model(name_or_path: str | Path) -> Path:
    """A model directory from a path, or from the name of a shipped model when no such path
    exists here (``bc-force-all`` -> ``models/bc-force-all`` wherever the command runs)."""
    path = Path(name_or_path)
    if path.exists():
        return path
    return shipped_models().get(str(name_or_path), path)
