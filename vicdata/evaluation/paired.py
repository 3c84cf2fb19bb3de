"""Paired comparisons: every claim about two controllers is a per-episode difference.

Two controllers evaluated by ``vicdata eval`` saw the same walls with the same per-episode
seeds, so episode e of one pairs with episode e of the other. A claim ("higher return",
"beats", "dominated") is the mean of the paired differences with its 95 % interval
(Student t), and the words are generated from it: where the interval holds zero the text says
"tied".
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from vicdata.evaluation.metrics import mean_ci

PAIR_KEYS = ("surface_family", "surface", "episode", "seed")
"""Columns that identify an episode; two rows pair when all of them agree."""


@dataclass(frozen=True)
class Paired:
    """Mean of ``a - b`` over paired episodes and the half-width of its 95 % interval."""

    mean: float
    half: float
    n: int

    @property
    def low(self) -> float:
        return self.mean - self.half

    @property
    def high(self) -> float:
        return self.mean + self.half

    def sign(self) -> int:
        """+1 if the interval lies above zero, -1 if below, 0 if it holds zero (tied)."""
        if not (np.isfinite(self.mean) and np.isfinite(self.half)):
            return 0
        if self.low > 0:
            return 1
        if self.high < 0:
            return -1
        return 0

    def scaled(self, factor: float) -> "Paired":
        """The same difference in other units (e.g. metres to millimetres)."""
        return Paired(self.mean * factor, self.half * factor, self.n)

    def text(self, fmt: str = "{:+.3g}") -> str:
        h = f" ± {self.half:.2g}" if np.isfinite(self.half) else ""
        return f"{fmt.format(self.mean)}{h} (paired, n = {self.n})"


def join_tables(paths, families=None) -> pd.DataFrame:
    """One table from the ``metrics.csv`` of several evaluations of the same suites, episodes and
    seed (an episode's seed depends on suite, episode and seed only, so their episodes pair). A
    controller (``policy_spec``) in more than one keeps the first table's rows; only the surface
    families ``families`` (default: the first table's) are kept."""
    tables, seen = [], set()
    for path in paths:
        t = pd.read_csv(path)
        families = set(t["surface_family"]) if families is None else set(families)
        t = t[~t["policy_spec"].isin(seen) & t["surface_family"].isin(families)]
        seen |= set(t["policy_spec"])
        tables.append(t)
    return pd.concat(tables, ignore_index=True)


def paired(table: pd.DataFrame, a: str, b: str, metric: str, by: str = "policy") -> Paired:
    """Paired difference ``a - b`` of ``metric`` between the rows whose ``by`` column is ``a``
    and those where it is ``b`` (same wall, same episode seed). Unpaired rows are left out;
    NaN differences (e.g. a crashed episode) too."""
    keys = [k for k in PAIR_KEYS if k in table.columns]
    left = table[table[by] == a].set_index(keys)[metric]
    right = table[table[by] == b].set_index(keys)[metric]
    d = (left - right).dropna()
    d = d[np.isfinite(d.to_numpy(dtype=float))]
    if len(d) == 0:
        return Paired(float("nan"), float("nan"), 0)
    m, h = mean_ci(d.to_numpy(dtype=float))
    return Paired(m, h, int(len(d)))


def verdict(diff: Paired, higher_is_better: bool, better: str = "better", worse: str = "worse") -> str:
    """``better`` / ``worse`` / ``tied`` for ``a`` against ``b`` from the interval of a - b."""
    s = diff.sign() * (1 if higher_is_better else -1)
    return better if s > 0 else worse if s < 0 else "tied"


def dominated_by(table: pd.DataFrame, who: str, keys, among, by: str = "policy") -> list[str]:
    """Controllers of ``among`` that dominate ``who`` in ``keys`` (all lower is better), judged
    on paired intervals: no key where ``who`` is significantly better (interval of who - other
    below zero) and at least one where it is significantly worse (interval above zero)."""
    out = []
    for other in among:
        if other == who:
            continue
        signs = [paired(table, who, other, k, by).sign() for k in keys]
        if all(s >= 0 for s in signs) and any(s > 0 for s in signs):
            out.append(other)
    return out


def return_claim(table: pd.DataFrame, who: str, others, by: str = "policy") -> dict:
    """Paired return of ``who`` against each of ``others``: {other: (Paired, verdict)} with the
    verdict ``higher`` / ``lower`` / ``tied``."""
    out = {}
    for other in others:
        d = paired(table, who, other, "reward", by)
        out[other] = (d, verdict(d, True, "higher", "lower"))
    return out


def return_sentence(table: pd.DataFrame, who: str, others, by: str = "policy") -> str:
    """One generated sentence on the return of ``who`` against ``others``."""
    claims = return_claim(table, who, others, by)
    if not claims:
        return ""
    words = {v for _, v in claims.values()}
    # the closest competitor: the smallest paired advantage of ``who``
    best = min(others, key=lambda o: claims[o][0].mean if np.isfinite(claims[o][0].mean) else np.inf)
    parts = []
    for kind in ("higher", "tied", "lower"):
        names = [o for o in others if claims[o][1] == kind]
        if names:
            parts.append(f"{kind} than {', '.join(names)}" if kind != "tied" else f"tied with {', '.join(names)}")
    head = ("a higher return than every one" if words == {"higher"} else "return " + "; ".join(parts))
    return (f"{head}; against the closest ({best}): {claims[best][0].text()} "
            f"[{claims[best][1]}]")
