"""Plots a person would rather look at than read."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from vicdata.control.reward import TERMS  # noqa: E402
from vicdata.evaluation.metrics import CONTACT_FLOOR_N  # noqa: E402
from vicdata.sim.table import step_table  # noqa: E402
from vicdata.surfaces import Surface  # noqa: E402


def _save(fig, path: Path, title: str | None = None, dpi: int = 110) -> Path:
    """Title, tight layout, write, close: how every figure here ends."""
    if title is not None:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def note(ax, text: str) -> None:
    """A plot's word on what it cannot show (``not enough data for ...``), in the middle of ``ax``."""
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", fontsize=8, color="0.3",
            bbox=dict(boxstyle="round", fc="0.95", ec="0.7"))


def _log_or_note(ax, values: list[float], axis: str, what: str) -> None:
    """Log scale on ``axis`` when every value is finite and positive; otherwise linear, with a note."""
    finite = [v for v in values if np.isfinite(v)]
    if finite and min(finite) > 0:
        (ax.set_xscale if axis == "x" else ax.set_yscale)("log")
    elif finite:
        ax.annotate(f"linear {axis} axis: some {what} are <= 0 (a log axis cannot show them)", (0.01, 0.99 if axis == "y" else 0.02),
                    xycoords="axes fraction", va="top" if axis == "y" else "bottom", fontsize=6, color="0.35")


def patch_crossings(table: pd.DataFrame, surface: Surface) -> list[tuple[float, float]]:
    """(time, friction) where the tip enters each patch."""
    ends = surface.arrays()["end"][:-1]
    out = []
    s = table["s_tip"].to_numpy()
    t = table["time"].to_numpy()
    for i, e in enumerate(ends):
        k = np.flatnonzero(s >= e)
        if len(k):
            out.append((float(t[k[0]]), surface.patches[i + 1].friction))
    return out


def plot_rollout(table: pd.DataFrame, surface: Surface, title: str, path: Path) -> Path:
    """Pitch, gains and contact-frame forces over time, patch boundaries marked."""
    fig, axes = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True)
    t = table["time"]
    axes[0].plot(t, table["pitch_deg"], color="C0")
    axes[0].set_ylabel("pitch [deg]")
    ax = axes[1]
    ax.plot(t, table["k_l"], color="C1", label="k_l [N/m]")
    ax.set_ylabel("k_l [N/m]", color="C1")
    ax2 = ax.twinx()
    ax2.plot(t, table["k_a"], color="C2", label="k_a [N m/rad]")
    ax2.set_ylabel("k_a [N m/rad]", color="C2")
    axes[2].plot(t, table["force_normal"], color="C3", label="normal (F/T, contact frame)")
    axes[2].plot(t, table["force_friction"], color="C4", label="friction")
    if "contact_force_n" in table:
        axes[2].plot(t, table["contact_force_n"], color="k", lw=0.7, ls=":", label="true contact force")
        axes[2].axhline(CONTACT_FLOOR_N, color="0.6", lw=0.6)
    axes[2].set_ylabel("contact force [N]")
    axes[2].legend(loc="upper left", fontsize=8)
    axes[2].set_xlabel("time [s]")
    for tc, mu in patch_crossings(table, surface):
        for a in axes:
            a.axvline(tc, color="0.5", ls="--", lw=0.8)
        axes[0].annotate(f"mu={mu:g}", (tc, 1.0), xycoords=("data", "axes fraction"),
                         fontsize=7, va="top", ha="left", color="0.35")
    for a in axes:
        a.grid(alpha=0.3)
    return _save(fig, path, title)


def plot_comparison(t, sim: dict, flight: dict, labels: dict, path: Path) -> Path:
    """Sim vs flight mean curves (with the spread over episodes), aligned at contact onset."""
    keys = [k for k in labels if k not in ("k_a",)]
    fig, axes = plt.subplots(len(keys), 1, figsize=(9, 2.2 * len(keys)), sharex=True)
    for ax, k in zip(axes, keys):
        for name, data, color in (("sim", sim, "C0"), ("flight", flight, "C3")):
            m, s = data[k].mean(0), data[k].std(0)
            ax.plot(t, m, color=color, label=f"{name} (n={len(data[k])})")
            ax.fill_between(t, m - s, m + s, color=color, alpha=0.2)
        if k == "k_l":
            ax2 = ax.twinx()
            for data, color in ((sim, "C0"), (flight, "C3")):
                ax2.plot(t, data["k_a"].mean(0), color=color, ls="--")
            ax2.set_ylabel("k_a (dashed)")
        ax.set_ylabel(labels[k])
        ax.axvline(0.0, color="0.4", lw=0.8)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper left", fontsize=8)
    axes[-1].set_xlabel("time since contact onset [s]")
    return _save(fig, path, "sim vs flight, aligned at the contact impact")


def plot_learning_curve(curve: list[dict], path: Path, title: str = "") -> Path:
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ep = [c["epoch"] for c in curve]
    losses = [float(c[k]) for c in curve for k in ("train_loss", "val_loss")]
    ax.plot(ep, [c["train_loss"] for c in curve], label="train")
    ax.plot(ep, [c["val_loss"] for c in curve], label="validation")
    if not any(np.isfinite(losses)):
        note(ax, "not enough data for a learning curve:\nno epoch has a finite loss")
    _log_or_note(ax, losses, "y", "losses")
    ax.set_xlabel("epoch")
    ax.set_ylabel("squared error to the teacher")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend()
    return _save(fig, path)


def plot_finetune(episodes, curve: list[dict], path: Path, title: str = "") -> Path:
    """Training-episode returns with each reward term (faint; bold: the mean over the last 50
    episodes), and the fixed-episode evaluations: return, and the time without contact."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    if len(episodes):
        for i, k in enumerate(("reward",) + TERMS):
            c = f"C{i}"
            axes[0].plot(episodes["episode"], episodes[k], color=c, lw=0.4, alpha=0.35)
            axes[0].plot(episodes["episode"], episodes[k].rolling(50, min_periods=1).mean(), color=c, label=k,
                         lw=1.8 if k == "reward" else 1.0)
        axes[0].legend(fontsize=7)
    axes[0].set_xlabel("training episode")
    axes[0].set_ylabel("episode return (and terms)")
    if curve:
        steps = [c["timesteps"] for c in curve]
        axes[1].plot(steps, [c["return"] for c in curve], "o-", color="C0")
        if all("contact_loss_s" in c for c in curve):
            twin = axes[1].twinx()
            twin.plot(steps, [c["contact_loss_s"] for c in curve], "s--", color="C3", ms=4)
            twin.set_ylabel("contact lost [s] (fixed episodes)", color="C3")
    axes[1].set_xlabel("environment steps")
    axes[1].set_ylabel("evaluation return (fixed episodes)", color="C0")
    for a in axes:
        a.grid(alpha=0.3)
    return _save(fig, path, title)


LOST_MARK_S = 0.05
"""Scatter points of controllers that lose contact for longer than this per slide get a red edge."""


def plot_eval_scatter(table: pd.DataFrame, path: Path) -> Path:
    """Position vs attitude tracking error (log-log), one point per controller and surface set;
    the study's contact criterion is marked (red edge and the time lost)."""
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    markers = "osD^v<>px*h"
    fams = list(dict.fromkeys(table["surface_family"]))
    pols = list(dict.fromkeys(table["policy"]))
    xs, ys = [], []
    for j, pol in enumerate(pols):
        for i, fam in enumerate(fams):
            rows = table[(table["policy"] == pol) & (table["surface_family"] == fam)]
            x, y = rows["position_rmse_m"].mean() * 1000, rows["attitude_rmse_deg"].mean()
            if not (np.isfinite(x) and np.isfinite(y)):
                continue
            xs.append(x)
            ys.append(y)
            const = pol.startswith("const")
            lost = rows["contact_loss_s"].mean() if "contact_loss_s" in rows else 0.0
            chatters = bool(np.isfinite(lost) and lost > LOST_MARK_S)
            ax.scatter(x, y, marker=markers[i % len(markers)], s=30 if const else 90,
                       color="0.55" if const else f"C{j % 10}", edgecolor="red" if chatters else "k",
                       lw=1.6 if chatters else 0.5, zorder=3 if not const else 2, label=(pol if i == 0 else None))
            if chatters:
                ax.annotate(f"{lost:.2f} s lost", (x, y), xytext=(4, -8), textcoords="offset points",
                            fontsize=5, color="red")
            if const:
                ax.annotate(pol.replace("const ", ""), (x, y), fontsize=5, color="0.4")
    for i, fam in enumerate(fams):
        ax.scatter([], [], marker=markers[i % len(markers)], color="w", edgecolor="k", label=fam)
    ax.scatter([], [], marker="o", color="w", edgecolor="red", lw=1.6,
               label=f"red edge: contact lost > {LOST_MARK_S:g} s per slide")
    if not xs:
        note(ax, "not enough data for a scatter:\nno controller has a finite position and attitude RMSE\n"
                 "(no episode reached the sliding phase)")
    _log_or_note(ax, xs, "x", "position errors")
    _log_or_note(ax, ys, "y", "attitude errors")
    ax.set_xlabel("position RMSE [mm] (sliding phase)")
    ax.set_ylabel("attitude RMSE [deg]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=6, ncol=2)
    return _save(fig, path, dpi=120)


def plot_eval_histories(histories: dict, cfg, path: Path, title: str = "") -> Path:
    """Pitch, gains and the true contact force of one episode for every controller."""

    fig, axes = plt.subplots(4, 1, figsize=(9, 9), sharex=True)
    tables = {name: step_table(steps, cfg) for name, steps in histories.items()}
    longest = max(map(len, tables.values()), default=0)
    if longest < 2:
        note(axes[0], f"not enough data for histories:\nthe longest episode has {longest} step(s)")
    for j, (name, t) in enumerate(tables.items()):
        const = name.startswith("const")
        style = {"lw": 0.7 if const else 1.6, "alpha": 0.5 if const else 1.0, "color": "0.6" if const else f"C{j % 10}",
                 "label": None if const else name}
        axes[0].plot(t["time"], t["pitch_deg"], **style)
        axes[1].plot(t["time"], t["k_l"], **style)
        axes[2].plot(t["time"], t["k_a"], **style)
        axes[3].plot(t["time"], t["contact_force_n"], **style)
    axes[3].axhline(CONTACT_FLOOR_N, color="k", lw=0.6, ls=":")          # the contact-loss floor
    for ax, lab in zip(axes, ("pitch [deg]", "k_l [N/m]", "k_a [N m/rad]", "true contact force [N]")):
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[0].plot([], [], color="0.6", label="constant grid")
    axes[0].legend(fontsize=7)
    axes[-1].set_xlabel("time [s]")
    return _save(fig, path, title)
