"""The history window: a feature vector with its own past at fixed lags, batch-first.

A window of ``taps`` taps ``stride`` control periods apart holds, at tick t, the features of
ticks t, t - stride, ..., t - (taps - 1) stride, tap-major (all features of the newest tap
first). Before the first tick of an episode the signal counts as constant at its first value
(every lag reads tick 0 until the window has filled). One definition for online (a delay line
of the last ``(taps - 1) stride`` vectors, newest first) and offline (indices into the episode).
"""
from __future__ import annotations

import numpy as np


def lags(taps: int, stride: int) -> np.ndarray:
    """The lag of every tap in control periods: 0, stride, ..., (taps - 1) stride."""
    return np.arange(taps) * stride


def line_length(taps: int, stride: int) -> int:
    """How many past vectors the delay line keeps."""
    return (taps - 1) * stride


def step(line: np.ndarray | None, x: np.ndarray, taps: int, stride: int) -> tuple[np.ndarray, np.ndarray]:
    """One tick: the window (B, taps F) of features ``x`` (B, F) and the next delay line (B, L, F),
    ``line[:, m - 1]`` the vector of m ticks ago. ``line`` None starts it at ``x``."""
    n = line_length(taps, stride)
    if line is None:
        line = np.repeat(x[:, None, :], n, axis=1)
    window = np.concatenate([x] + [line[:, m - 1] for m in lags(taps, stride)[1:]], -1)
    return window, np.concatenate([x[:, None, :], line[:, :-1]], 1) if n else line


def offline(x: np.ndarray, taps: int, stride: int) -> np.ndarray:
    """The window (T, taps F) at every tick of one episode's features ``x`` (T, F)."""
    rows = np.maximum(np.arange(len(x))[:, None] - lags(taps, stride)[None, :], 0)     # (T, taps)
    return x[rows].reshape(len(x), -1)


def names(base: list[str], taps: int, spacing_s: float) -> list[str]:
    """Tap-major names: the newest tap keeps the features' own names, older ones carry their age."""
    return list(base) + [f"{n}@-{k * spacing_s:g}s" for k in range(1, taps) for n in base]
