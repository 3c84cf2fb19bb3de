"""The resume checkpoint of a fine-tuning run: one file, written atomically, read without running
code from it.

The torch part (weights, optimiser, the kept checkpoint, the torch RNG) is stored by
``torch.save`` and read back with ``weights_only=True``. The rest (the vector environments
mid-episode, numpy RNGs, SB3's rollout state, the learning curve) is a pickle that is read by an
unpickler which builds only the classes such a checkpoint holds (vicdata's own, numpy's arrays and
generators, MuJoCo's model and data, gymnasium's spaces) and refuses anything else by name.
"""
from __future__ import annotations

import io
import os
import pickle
from pathlib import Path

import torch

from vicdata.errors import VicdataError

ALLOWED = {
    ("numpy", "dtype"), ("numpy", "ndarray"), ("numpy._core.multiarray", "_reconstruct"),
    ("numpy._core.multiarray", "scalar"), ("numpy._core.numeric", "_frombuffer"),
    ("numpy.random._pickle", "__randomstate_ctor"), ("numpy.random._pickle", "__generator_ctor"),
    ("numpy.random._pickle", "__bit_generator_ctor"), ("numpy.random._mt19937", "MT19937"),
    ("numpy.random._pcg64", "PCG64"), ("numpy.random.bit_generator", "SeedSequence"),
    ("numpy.random.bit_generator", "__pyx_unpickle_SeedSequence"),
    ("mujoco._structs", "MjModel"), ("mujoco._structs", "MjData"),
    ("collections", "deque"), ("collections", "OrderedDict"),
    ("builtins", "set"), ("builtins", "frozenset"), ("builtins", "slice"), ("builtins", "complex"),
}
"""(module, name) pairs outside vicdata and gymnasium.spaces that a checkpoint may build."""
CLASS_MODULES = ("vicdata.", "gymnasium.spaces.")
"""Modules whose classes (types only, never functions) a checkpoint may build."""


class _Unpickler(pickle.Unpickler):
    def find_class(self, module: str, name: str):
        if "." not in name:
            if (module, name) in ALLOWED:
                return super().find_class(module, name)
            if module.startswith(CLASS_MODULES):
                obj = super().find_class(module, name)
                if isinstance(obj, type):
                    return obj
        raise pickle.UnpicklingError(f"refuses to build {module}.{name}")


def write(path: Path, state: dict, tensors: dict) -> None:
    """``state`` (picklable) and ``tensors`` (what ``torch.save`` stores) in one file, replacing the
    previous one only once it is whole."""
    blob = io.BytesIO()
    torch.save(tensors, blob)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        pickle.dump({**state, "_torch": blob.getvalue()}, f, protocol=pickle.HIGHEST_PROTOCOL)
    os.replace(tmp, path)


def read(path: Path) -> tuple[dict, dict]:
    """``(state, tensors)`` of :func:`write`; one line naming the file when it cannot be read."""
    try:
        with open(path, "rb") as f:
            state = _Unpickler(f).load()
        tensors = torch.load(io.BytesIO(state.pop("_torch")), weights_only=True)
    except Exception as exc:  # noqa: BLE001 - any failure means a damaged or foreign checkpoint
        raise VicdataError(f"{path}: cannot be read as a vicdata resume checkpoint ({type(exc).__name__}: {exc}); "
                           "start again without --resume") from None
    return state, tensors
