"""The package's top-level functions (``vicdata.load_dataset``), above every layer they use."""
from __future__ import annotations

import sys

from vicdata.data.load import NotGenerated, load_dataset as _load
from vicdata.generate import generate as _generate, read_recipe


def load_dataset(name_or_path, split: str = "train", columns=None, generate: bool = True):
    """Load a vicdata (or any LeRobot v3.0) dataset by catalogue name or path; see
    :func:`vicdata.data.load.load_dataset`.

    A catalogue dataset that is not on this machine yet is generated from its recipe first
    (as ``vicdata generate --recipe NAME`` would, with a progress bar; the simulation is
    deterministic, so every machine gets the same frames); ``generate=False`` raises instead."""
    try:
        return _load(name_or_path, split=split, columns=columns)
    except NotGenerated as missing:
        if not generate:
            raise
        recipe = read_recipe(missing.name)
        print(f"vicdata: generating the catalogue dataset {missing.name!r} ({recipe.episodes} episodes) "
              f"into {missing.path}", file=sys.stderr)
        _generate(recipe, missing.path)
        return _load(name_or_path, split=split, columns=columns)
