"""The named feature sets: data in ``vicdata/features/sets/NAME.yaml``, one file per set.

A set file is a pipeline spec without its ``contact`` (the tool's mass and arm come from the
vehicle the pipeline is built for) and, for a set meant for a two-tower student, ``k_l_inputs``:
the features its k_l tower reads (``train-bc --k-l-inputs``). Add a set by adding a file."""
from __future__ import annotations

import copy
from functools import cache
from importlib import resources

from vicdata import documents
from vicdata.features.spec import PipelineError

_SET_DIR = resources.files("vicdata.features") / "sets"


@cache
def _read() -> tuple[dict[str, dict], dict[str, tuple[str, ...]]]:
    specs, towers = {}, {}
    for entry in sorted(_SET_DIR.iterdir(), key=lambda p: p.name):
        if not entry.name.endswith(".yaml"):
            continue
        source = f"feature set {entry.name}"
        data = documents.parse(entry.read_text(), source, PipelineError)
        if not isinstance(data, dict) or data.get("name") != entry.name.removesuffix(".yaml"):
            raise PipelineError(f"{source}: name: expected {entry.name.removesuffix('.yaml')!r} (the file's name)")
        k_l = data.pop("k_l_inputs", None)
        if k_l is not None:
            names = [f["name"] for f in data.get("features", [])]
            unknown = [k for k in k_l if k not in names]
            if unknown:
                raise PipelineError(f"{source}: k_l_inputs: {unknown} are not features of the set")
            towers[data["name"]] = tuple(k_l)
        specs[data["name"]] = data
    return specs, towers


def set_names() -> list[str]:
    """Every named set, sorted."""
    return list(_read()[0])


def feature_set(name: str) -> dict:
    """A copy of the named set's spec (no ``contact``)."""
    specs = _read()[0]
    if name not in specs:
        raise PipelineError(f"feature set {name!r}: unknown (available: {', '.join(specs)})")
    return copy.deepcopy(specs[name])


def k_l_inputs(name: str) -> tuple[str, ...]:
    """The k_l tower's inputs of a set made for a two-tower student."""
    towers = _read()[1]
    if name not in towers:
        raise PipelineError(f"feature set {name!r}: names no k_l tower inputs (sets that do: {', '.join(towers)})")
    return towers[name]
