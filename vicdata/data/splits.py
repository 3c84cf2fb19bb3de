"""Deterministic episode-level splits and split expressions (``train[:80%]``)."""
from __future__ import annotations

import re

import numpy as np

from vicdata.errors import VicdataError

FRACTIONS = {"validation": 0.1, "test": 0.1}


def make_splits(n: int, seed: int) -> dict[str, list[int]]:
    """A seeded permutation of the n episodes cut 80 / 10 / 10 (validation and test get at
    least one episode once there are three)."""
    perm = np.random.default_rng([seed, 0x5917]).permutation(n)
    n_val = max(1, round(FRACTIONS["validation"] * n)) if n >= 3 else 0
    n_test = max(1, round(FRACTIONS["test"] * n)) if n >= 3 else 0
    val, test, train = perm[:n_val], perm[n_val:n_val + n_test], perm[n_val + n_test:]
    return {"train": sorted(map(int, train)), "validation": sorted(map(int, val)),
            "test": sorted(map(int, test))}


_SLICE = re.compile(r"^(?P<name>[a-z]+)(\[(?P<a>-?\d+%?)?:(?P<b>-?\d+%?)?\])?$")


def select_episodes(split: str, splits: dict[str, list[int]], n: int) -> list[int]:
    """Episodes of a split expression: a name (or ``all``), optionally sliced by count or %."""
    m = _SLICE.match(split.strip())
    if not m or (m["name"] not in splits and m["name"] != "all"):
        raise VicdataError(f"split {split!r}: expected one of {sorted(splits) + ['all']}, optionally "
                           "sliced like train[:80%] or train[10:20]")
    eps = list(range(n)) if m["name"] == "all" else list(splits[m["name"]])

    def bound(text, default):
        if text is None:
            return default
        if text.endswith("%"):
            return int(round(len(eps) * int(text[:-1]) / 100))
        return int(text)
    chosen = eps[bound(m["a"], 0):bound(m["b"], len(eps))]
    if not chosen and split.strip() != m["name"]:
        # a slice that selects nothing is a mistake, never an empty dataset
        raise VicdataError(f"split {split!r}: selects no episode ({m['name']} has {len(eps)} episode"
                           f"{'' if len(eps) == 1 else 's'}); widen the slice or use {m['name']!r}")
    return chosen
