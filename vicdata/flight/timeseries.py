"""Aligning topics on one clock and resampling them to the dataset's frame grid, batch-first.

Linear interpolation for vectors, slerp for orientations. A frame whose bracketing samples are
further apart than ``dropout_factor`` nominal periods (or that lies outside a topic's samples)
is flagged as a dropout of that topic: it is still interpolated, but never silently.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Series:
    """One topic: sample times on the recorder clock (N,) and values (N, D)."""

    t: np.ndarray
    values: np.ndarray
    time_source: str = "header"
    clock_offset: float = 0.0
    nonfinite_times: np.ndarray | None = None

    @property
    def period(self) -> float:
        d = np.diff(self.t)
        return float(np.median(d)) if len(d) else np.inf


CLOCK_BACK_S = 0.1
"""A topic's clock goes back when a message is dated more than this before an earlier one of the
same topic (in the order recorded): far beyond the reordering of transport (milliseconds), it is
a clock step (NTP, a driver restarting its clock), which sorting would fold into the log."""


def clock_jump(t: np.ndarray, tolerance: float = CLOCK_BACK_S) -> tuple[int, float, float] | None:
    """Where the clock of the times ``t`` (in the order recorded) first goes back by more than
    ``tolerance``: (index of that sample, the latest time before it, its time); None if never."""
    t = np.asarray(t, dtype=np.float64)
    if len(t) < 2:
        return None
    latest = np.maximum.accumulate(t)
    back = np.flatnonzero(latest[:-1] - t[1:] > tolerance)
    if not len(back):
        return None
    i = int(back[0]) + 1
    return i, float(latest[i - 1]), float(t[i])


def clock_step(clock: str, jump: tuple[int, float, float]) -> str:
    """The words for a ``clock`` that goes back (a :func:`clock_jump` result), and what to do:
    the first half of a one-line refusal, also the warning of ``--salvage``."""
    _, before, after = jump
    return (f"{clock} goes back {before - after:.3f} s at {before:.3f} s into the log (to {after:.3f} s); sorting "
            "by time would fold the stretches before and after it into one; pass --salvage to ingest the messages "
            "before the step")


def clock_offset(stamps: np.ndarray, log_times: np.ndarray) -> float:
    """Offset that maps a topic's header stamps onto the recorder clock: the 5th percentile
    of log_time - stamp (the clock offset plus the smallest transport latency)."""
    return float(np.percentile(log_times - stamps, 5.0))


def bracket(series: Series, grid: np.ndarray, dropout_factor: float):
    """Index of the sample at or before each grid time, the interpolation weight, and dropout."""
    t = series.t
    i = np.clip(np.searchsorted(t, grid, side="right") - 1, 0, max(len(t) - 2, 0))
    t0, t1 = t[i], t[np.minimum(i + 1, len(t) - 1)]
    span = np.maximum(t1 - t0, 1e-12)
    u = np.clip((grid - t0) / span, 0.0, 1.0)
    outside = (grid < t[0] - 1e-9) | (grid > t[-1] + 1e-9)
    dropout = outside | ((t1 - t0) > dropout_factor * series.period)
    return i, u, dropout


def resample_linear(series: Series, grid: np.ndarray, dropout_factor: float):
    i, u, dropout = bracket(series, grid, dropout_factor)
    v = series.values
    j = np.minimum(i + 1, len(v) - 1)
    return v[i] + u[:, None] * (v[j] - v[i]), dropout


def slerp(q0: np.ndarray, q1: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Spherical interpolation of (N, 4) unit quaternions (w, x, y, z), shortest arc."""
    dot = (q0 * q1).sum(-1)
    q1 = np.where(dot[:, None] < 0, -q1, q1)
    dot = np.abs(dot)
    theta = np.arccos(np.clip(dot, -1.0, 1.0))
    small = theta < 1e-6
    s = np.where(small, 1.0, np.sin(theta))
    w0 = np.where(small, 1.0 - u, np.sin((1.0 - u) * theta) / s)
    w1 = np.where(small, u, np.sin(u * theta) / s)
    q = w0[:, None] * q0 + w1[:, None] * q1
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def resample_quat(series: Series, grid: np.ndarray, dropout_factor: float):
    i, u, dropout = bracket(series, grid, dropout_factor)
    v = series.values
    j = np.minimum(i + 1, len(v) - 1)
    return slerp(v[i], v[j], u), dropout


def nonfinite_frames(series: Series, grid: np.ndarray, fps: float) -> np.ndarray:
    """Frames within one frame period of a dropped non-finite sample."""
    if series.nonfinite_times is None or len(series.nonfinite_times) == 0:
        return np.zeros(len(grid), dtype=bool)
    d = np.abs(grid[:, None] - series.nonfinite_times[None, :]).min(1)
    return d <= 1.0 / fps
