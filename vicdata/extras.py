"""Optional dependencies, installed with extras: ``pip install "vicdata[ray]"`` (``lerobot``,
``export``, ``all``). A feature whose extra is missing fails in one line naming the install."""
from __future__ import annotations

import importlib
from types import ModuleType

from vicdata.errors import VicdataError

EXTRAS = {"ray": "ray", "lerobot": "lerobot", "datasets": "lerobot", "onnx": "export", "onnxruntime": "export",
          "tensorboard": "tensorboard"}
"""The extra that installs each optional top-level module."""


class MissingExtra(VicdataError):
    """An optional dependency that is not installed."""


def require(module: str, feature: str) -> ModuleType:
    """Import ``module`` or raise :class:`MissingExtra` naming the ``pip install`` that brings it."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        top = module.split(".")[0]
        if exc.name is not None and exc.name.split(".")[0] != top:
            raise                                  # the module is there but broken: a real bug
        extra = EXTRAS.get(top, "all")
        raise MissingExtra(f"{feature} needs {top!r}, which is not installed: pip install \"vicdata[{extra}]\"") from None
