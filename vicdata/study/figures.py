"""The study's figures (``out/study/*.png``), each from a table of per-episode metrics."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from vicdata.plotting import _save, plot_eval_scatter
import matplotlib
import matplotlib.pyplot as plt


def _plt():
    matplotlib.use("Agg")
    return plt


def grouped_bars(table: pd.DataFrame, path: Path, title: str, ylabel: str) -> Path:
    """One group of bars per column of ``table`` (suites), one bar per row (controllers)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(max(7.0, 0.9 * len(table) + 3), 3.6))
    x = np.arange(table.shape[1])
    width = 0.8 / max(1, len(table))
    for k, (name, row) in enumerate(table.iterrows()):
        ax.bar(x + (k - (len(table) - 1) / 2) * width, row.values, width, label=name)
    ax.set_xticks(x, table.columns)
    ax.set_ylabel(ylabel)
    ax.legend(fontsize=7, ncol=2)
    return _save(fig, path, title)


def scatter(main: pd.DataFrame, who: list[str], path: Path) -> Path:
    sub = main[main["controller"].isin(who)].copy()
    sub["policy"] = sub["controller"]
    return plot_eval_scatter(sub, path)


def learning_curves(curves: dict[str, pd.DataFrame], offsets: dict[str, int], path: Path, episodes: int) -> Path:
    """Return on fixed episodes against the RL environment steps (left) and against the total
    simulator steps spent (right: the teacher-labelled steps behind a run are its x offset)."""
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), sharey=True)
    for label, c in curves.items():
        axes[0].plot(c["timesteps"], c["return"], "o-", label=label)
        axes[1].plot(c["timesteps"] + offsets.get(label, 0), c["return"], "o-", label=label)
    axes[0].set_xlabel("RL environment steps")
    axes[1].set_xlabel("simulator steps (teacher-labelled + RL)")
    axes[0].set_ylabel(f"mean return ({episodes} fixed episodes)")
    if curves:
        axes[0].legend(fontsize=8)
    else:                                         # a study run with --eval-every 0 has no curve
        axes[0].text(0.5, 0.5, "no learning curve (--eval-every 0)", ha="center", transform=axes[0].transAxes)
    return _save(fig, path, "(c) BC vs BC + PPO vs direct RL; the RL teacher")
