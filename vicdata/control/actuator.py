"""Simplified actuator: per-axis wrench saturation + a fixed delay, batch-first."""
from __future__ import annotations

import numpy as np


def saturate(wrench: np.ndarray, limits: np.ndarray) -> np.ndarray:
    """Clip (B, 6) feedback wrenches per axis to +-limits (B, 6) (force limit on the first
    three axes, torque limit on the last three)."""
    return np.minimum(np.maximum(wrench, -limits), limits)


def lag_step(previous: np.ndarray, command: np.ndarray, alpha: float, max_step: np.ndarray) -> np.ndarray:
    """First-order lag ``y += alpha (u - y)`` with the change per step clipped to +-max_step (6,)."""
    change = np.minimum(np.maximum(alpha * (command - previous), -max_step), max_step)
    return previous + change


class DelayLine:
    """A per-episode fixed delay of ``delays[b]`` control periods on (B, 6) commands.

    ``push(w)`` stores this period's command and returns the one issued ``delays``
    periods ago (the initial history is ``fill``: zero feedback, i.e. hover)."""

    def __init__(self, delays: np.ndarray, dim: int = 6, fill: np.ndarray | None = None,
                 size: int | None = None):
        self.delays = np.array(delays, dtype=int)
        if np.any(self.delays < 0):
            raise ValueError(f"delays must be >= 0, got {self.delays}")
        self.size = int(self.delays.max()) + 1 if size is None else int(size)
        if self.size < int(self.delays.max()) + 1:
            raise ValueError(f"DelayLine: size {self.size} holds no delay of {int(self.delays.max())} periods")
        b = len(self.delays)
        self.buffer = np.zeros((b, self.size, dim)) if fill is None else np.repeat(
            np.asarray(fill)[:, None, :], self.size, 1).copy()
        self.t = 0
        self._rows = np.arange(b)

    def push(self, command: np.ndarray) -> np.ndarray:
        self.buffer[:, self.t % self.size] = command
        out = self.buffer[self._rows, (self.t - self.delays) % self.size].copy()
        self.t += 1
        return out

    def replace_rows(self, rows: np.ndarray, other: "DelayLine") -> None:
        """Restart rows ``rows`` as ``other``'s (a fresh line, nothing pushed yet: all history is
        its fill), whatever this line's phase."""
        if other.t != 0 or other.size != self.size:
            raise ValueError("DelayLine.replace_rows: needs a fresh line of the same size")
        self.delays[rows] = other.delays
        self.buffer[rows] = other.buffer

    def state_dict(self) -> dict:
        """What changes as commands are pushed (the history and the phase), as plain data; the
        delays are the episodes' own (drawn from their seeds)."""
        return {"buffer": self.buffer.copy(), "t": int(self.t)}

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict` (an array of this line's shape)."""
        self.buffer[...] = state["buffer"]
        self.t = int(state["t"])
