"""The resume checkpoint of a fine-tuning run: a directory of data, written atomically, read
without running anything from it.

``OUT/.resume/`` holds three files, none of which can name a class or a function:

* ``state.json``: numbers, strings, lists and dicts (the run's options, the learning curve, SB3's
  counters, the optimiser's settings, the environments' bookkeeping, generator states);
* ``arrays.npz``: numpy arrays (read with ``allow_pickle=False``: an object array is refused);
* ``tensors.safetensors``: the tensors (weights, the optimiser's moments, the kept checkpoint, the
  torch generator's state).

A checkpoint is one tree of plain data (:func:`write`): each numpy array is stored in
``arrays.npz`` and each tensor in ``tensors.safetensors`` under its path in the tree (``a/b/c``),
the rest in ``state.json``; :func:`read` puts the tree together again. The objects of a resumed
run are built by code from its options, exactly as a new run builds them; only their numbers come
from the checkpoint, and :func:`conform` first checks every entry against the kind and shape the
new run holds (a missing entry, another dtype or shape, an unexpected key is one line naming the
file and the entry).

:func:`write` fills a sibling ``.tmp`` directory and swaps it in with two renames (the previous
checkpoint is moved to ``.old`` first and deleted last); a run killed at any point leaves a whole
checkpoint, which :func:`find` returns.
"""
from __future__ import annotations

import json
import os
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from safetensors.torch import load_file, save_file

from vicdata.errors import VicdataError

FORMAT = "vicdata finetune resume 1"
"""The ``format`` entry of a checkpoint of this layout."""
STATE, ARRAYS, TENSORS = "state.json", "arrays.npz", "tensors.safetensors"
FILES = (STATE, ARRAYS, TENSORS)
AGAIN = "start again without --resume"
"""How every message about a checkpoint that cannot be used ends."""


def _tmp(directory: Path) -> Path:
    return directory.with_name(directory.name + ".tmp")


def _old(directory: Path) -> Path:
    return directory.with_name(directory.name + ".old")


# -- writing -------------------------------------------------------------------------------
def _split(tree: Any, path: tuple, arrays: dict, tensors: dict) -> Any:
    """The JSON part of ``tree``; its arrays and tensors put into ``arrays`` / ``tensors``."""
    if isinstance(tree, dict):
        out = {}
        for k, v in tree.items():
            if not isinstance(k, str) or "/" in k or not k:
                raise ValueError(f"resume checkpoint: key {k!r} at {'/'.join(path)} (keys are non-empty strings "
                                 "without '/')")
            if isinstance(v, np.ndarray):
                arrays["/".join((*path, k))] = np.ascontiguousarray(v)
            elif isinstance(v, torch.Tensor):
                tensors["/".join((*path, k))] = v.detach().clone().contiguous()
            else:
                out[k] = _split(v, (*path, k), arrays, tensors)
        return out
    if isinstance(tree, (list, tuple)):
        if any(isinstance(v, (np.ndarray, torch.Tensor)) for v in tree):
            raise ValueError(f"resume checkpoint: an array inside the list {'/'.join(path)}")
        return [_split(v, (*path, str(i)), arrays, tensors) for i, v in enumerate(tree)]
    if isinstance(tree, np.generic):
        return tree.item()
    if tree is None or isinstance(tree, (bool, int, float, str)):
        return tree
    raise TypeError(f"resume checkpoint: {'/'.join(path)} is a {type(tree).__name__}, not plain data")


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write(directory: str | Path, tree: dict) -> None:
    """Write ``tree`` (dicts with string keys, lists, numbers, strings, None, numpy arrays, torch
    tensors) as the checkpoint ``directory``, replacing the previous one only once it is whole."""
    directory = Path(directory)
    arrays, tensors = {}, {}
    state = _split(tree, (), arrays, tensors)
    tmp, old = _tmp(directory), _old(directory)
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    (tmp / STATE).write_text(json.dumps(state), encoding="utf-8")
    np.savez(tmp / ARRAYS, allow_pickle=False, **arrays)
    save_file(tensors, str(tmp / TENSORS))
    for name in FILES:
        _fsync(tmp / name)
    _fsync(tmp)
    if directory.is_dir():
        shutil.rmtree(old, ignore_errors=True)
        os.replace(directory, old)                 # a kill from here on leaves ``old`` whole
    os.replace(tmp, directory)
    _fsync(directory.parent)
    shutil.rmtree(old, ignore_errors=True)


def remove(directory: str | Path) -> None:
    """Delete the checkpoint ``directory`` and what an interrupted write left beside it."""
    directory = Path(directory)
    for d in (directory, _tmp(directory), _old(directory)):
        shutil.rmtree(d, ignore_errors=True)


# -- reading -------------------------------------------------------------------------------
def find(directory: str | Path) -> Path | None:
    """The whole checkpoint at ``directory``: itself, or the previous one if a run was killed
    between the two renames of :func:`write`; None if there is none."""
    directory = Path(directory)
    if directory.is_dir():
        return directory
    return _old(directory) if _old(directory).is_dir() else None


def _refuse(path: Path, what: str) -> VicdataError:
    return VicdataError(f"{path}: {what}; {AGAIN}")


def read(directory: str | Path) -> dict:
    """The tree :func:`write` wrote to ``directory`` (not yet checked: :func:`conform`); one line
    naming the file when one is missing or cannot be read."""
    directory = Path(directory)
    for name in FILES:
        if not (directory / name).is_file():
            raise _refuse(directory / name, "missing from the resume checkpoint")
    path = directory / STATE
    try:
        tree = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise _refuse(path, f"cannot be read as JSON ({exc})") from None
    if not isinstance(tree, dict):
        raise _refuse(path, f"holds a JSON {type(tree).__name__}, expected an object")
    path = directory / ARRAYS
    try:
        with np.load(path, allow_pickle=False) as npz:
            if not isinstance(npz, np.lib.npyio.NpzFile):
                raise ValueError("a single array, not an .npz archive")
            arrays = {k: npz[k] for k in npz.files}
    except Exception as exc:  # noqa: BLE001 - numpy raises many kinds for a damaged archive
        raise _refuse(path, f"cannot be read as numpy arrays ({type(exc).__name__}: {exc})") from None
    path = directory / TENSORS
    try:
        tensors = load_file(str(path))
    except Exception as exc:  # noqa: BLE001 - safetensors raises its own kinds for a damaged file
        raise _refuse(path, f"cannot be read as safetensors ({type(exc).__name__}: {exc})") from None
    for name, values in ((ARRAYS, arrays), (TENSORS, tensors)):
        for key, value in values.items():
            *parents, leaf = key.split("/")
            node = tree
            for p in parents:
                node = node.setdefault(p, {}) if isinstance(node, dict) else None
            if not isinstance(node, dict) or not leaf or leaf in node:
                raise _refuse(directory / name, f"{key.replace('/', '.')}: does not fit the checkpoint's other files "
                                                "(the same entry twice, or under a value that is not a dict)")
            node[leaf] = value
    return tree


# -- checking ------------------------------------------------------------------------------
@dataclass(frozen=True)
class Records:
    """A template entry: a list of any length of flat records (dicts). With ``example`` each
    record has exactly its keys, each of the example value's type; without, any string keys with
    numbers, strings, booleans or None."""

    example: dict | None = None


@dataclass(frozen=True)
class Scalars:
    """A template entry: a list of any length of values of the ``types`` (exactly those types)."""

    types: tuple = (bool, int, float)


@dataclass(frozen=True)
class Maybe:
    """A template entry: None or what ``template`` says."""

    template: Any


@dataclass(frozen=True)
class SomeOf:
    """A template entry: a dict whose keys are some of ``template``'s, each as it says."""

    template: dict


class _Mismatch(Exception):
    def __init__(self, path: list, problem: str, leaf: Any = None):
        self.path, self.problem, self.leaf = path, problem, leaf


def _kind(x: Any) -> str:
    if isinstance(x, np.ndarray):
        return f"an array of {x.dtype} and shape {tuple(x.shape)}"
    if isinstance(x, torch.Tensor):
        return f"a tensor of {str(x.dtype).removeprefix('torch.')} and shape {tuple(x.shape)}"
    return {type(None): "null", bool: "a boolean", int: "an integer", float: "a number", str: "a string",
            list: "a list", dict: "an object"}.get(type(x), type(x).__name__)


def file_of(leaf: Any) -> str:
    """The file of a checkpoint that holds a value like ``leaf``."""
    if isinstance(leaf, np.ndarray):
        return ARRAYS
    if isinstance(leaf, torch.Tensor):
        return TENSORS
    return STATE


_JSON_SCALARS = (bool, int, float, str, type(None))


def _conform(data: Any, template: Any, path: list) -> Any:
    if isinstance(template, Maybe):
        return None if data is None else _conform(data, template.template, path)
    if isinstance(template, (dict, SomeOf)):
        spec = template.template if isinstance(template, SomeOf) else template
        if not isinstance(data, dict):
            raise _Mismatch(path, f"{_kind(data)}, expected an object", data)
        for k in data:
            if k not in spec:
                raise _Mismatch([*path, k], "is not an entry of a resume checkpoint", data[k])
        if isinstance(template, dict):
            for k, v in spec.items():
                if k not in data:
                    raise _Mismatch([*path, k], "missing", v)
        return {k: _conform(data[k], v, [*path, k]) for k, v in spec.items() if k in data}
    if isinstance(template, (Records, Scalars)) or (isinstance(template, list) and not template):
        if not isinstance(data, list):
            raise _Mismatch(path, f"{_kind(data)}, expected a list", data)
        if isinstance(template, Scalars):
            for i, v in enumerate(data):
                if type(v) not in template.types:
                    raise _Mismatch([*path, i], f"{_kind(v)}, expected one of "
                                                f"{', '.join(t.__name__ for t in template.types)}", v)
            return list(data)
        example = template.example if isinstance(template, Records) else None
        out = []
        for i, record in enumerate(data):
            if example is not None:
                out.append(_conform(record, example, [*path, i]))
                continue
            if not isinstance(record, dict):
                raise _Mismatch([*path, i], f"{_kind(record)}, expected an object", record)
            for k, v in record.items():
                if type(v) not in _JSON_SCALARS:
                    raise _Mismatch([*path, i, k], f"{_kind(v)}, expected a number, string, boolean or null", v)
            out.append(dict(record))
        return out
    if isinstance(template, (list, tuple)):
        if not isinstance(data, list) or len(data) != len(template):
            what = f"a list of {len(data)}" if isinstance(data, list) else _kind(data)
            raise _Mismatch(path, f"{what}, expected a list of {len(template)}", data)
        return [_conform(d, t, [*path, i]) for i, (d, t) in enumerate(zip(data, template))]
    if isinstance(template, (np.ndarray, torch.Tensor)):
        kind = np.ndarray if isinstance(template, np.ndarray) else torch.Tensor
        if not isinstance(data, kind) or data.dtype != template.dtype or tuple(data.shape) != tuple(template.shape):
            raise _Mismatch(path, f"{_kind(data)}, expected {_kind(template)}", data if isinstance(
                data, (np.ndarray, torch.Tensor)) else template)
        return data
    if template is None or isinstance(template, (bool, int, float, str)):
        if type(data) is not type(template):
            raise _Mismatch(path, f"{_kind(data)}, expected {_kind(template)}", data)
        return data
    raise TypeError(f"resume checkpoint template: {type(template).__name__} at {path}")


def field_name(path) -> str:
    """``a.b[3].c`` for the path ``["a", "b", 3, "c"]``."""
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


def template_of(tree: Any) -> Any:
    """A tree as the checkpoint stores it (tuples as lists, numpy scalars as numbers): the
    template a checkpoint of it is checked against."""
    if isinstance(tree, dict):
        return {k: template_of(v) for k, v in tree.items()}
    if isinstance(tree, (list, tuple)):
        return [template_of(v) for v in tree]
    if isinstance(tree, np.generic):
        return tree.item()
    return tree


def conform(data: dict, template: dict, directory: Path) -> dict:
    """``data`` (what :func:`read` returned) checked entry by entry against ``template`` (the
    same tree as this run holds it: its values give each entry's type, dtype and shape; see
    :class:`Records`, :class:`Scalars`, :class:`Maybe`, :class:`SomeOf`), its dicts in the
    template's order; one line naming the file and the entry otherwise."""
    try:
        return _conform(data, template, [])
    except _Mismatch as m:
        raise _refuse(Path(directory) / file_of(m.leaf), f"{field_name(m.path) or 'the checkpoint'}: "
                                                        f"{m.problem}") from None


def refuse(directory: Path, tree: dict, field: str, problem: str) -> VicdataError:
    """The one-line error of an entry (dotted ``field``) of a checked checkpoint ``tree`` whose
    value cannot be used (out of range), naming the file that holds it."""
    node: Any = tree
    for part in field.replace("[", ".[").split("."):
        if isinstance(node, list) and part.startswith("[") and part[1:-1].isdigit() and int(part[1:-1]) < len(node):
            node = node[int(part[1:-1])]
        elif isinstance(node, dict) and part in node:
            node = node[part]
        else:
            break
    return _refuse(Path(directory) / file_of(node), f"{field}: {problem}")
