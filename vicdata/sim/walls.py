"""Batch-first wall geometry: the true profile, the tip's geometric gap, privileged info.

Profiles are sampled once per episode on a fine grid along the sliding path, so
that every per-step query is a single gather (a numpy call costs microseconds;
at a batch of one their count, not their size, sets the speed).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vicdata.sim.model import LEAD_IN, patch_boxes
from vicdata.surfaces import Surface

LOOKAHEAD = (0.0, 0.02, 0.05, 0.1)
"""Distances ahead of the tip along the sliding direction at which teachers see the surface [m]."""
GRID_DS = 0.001
"""Resolution of the sampled profiles [m]."""
_NEIGHBOURS = np.array([-1, 0, 1])


@dataclass
class Grid:
    """Per-episode samples (B, G) of a function of the path coordinate, s = s0 + k ds."""

    values: np.ndarray
    s0: float
    ds: float

    def index(self, s: np.ndarray) -> np.ndarray:
        k = np.rint((s - self.s0) / self.ds).astype(np.intp)
        return np.minimum(np.maximum(k, 0), self.values.shape[1] - 1)

    def nearest(self, s: np.ndarray) -> np.ndarray:
        """Values at s (B,) or (B, K), nearest sample."""
        k = self.index(s)
        rows = np.arange(self.values.shape[0]).reshape((-1,) + (1,) * (k.ndim - 1))
        return self.values[rows, k]

    def linear(self, s: np.ndarray) -> np.ndarray:
        """Values at s (B,), linear interpolation."""
        u = np.minimum(np.maximum((s - self.s0) / self.ds, 0.0), self.values.shape[1] - 1.000001)
        k = u.astype(np.intp)
        rows = np.arange(self.values.shape[0])
        y0 = self.values[rows, k]
        return y0 + (u - k) * (self.values[rows, k + 1] - y0)


@dataclass
class Walls:
    """B walls: patch boxes for the exact geometric gap, and sampled true profiles."""

    friction: np.ndarray      # (B, P) padded with the last patch
    tilt: np.ndarray          # (B, P) [rad]
    box_centre: np.ndarray    # (B, P, 3) world
    box_half: np.ndarray      # (B, P, 3)
    box_cos: np.ndarray       # (B, P) cos/sin of the box rotation (-tilt) about y
    box_sin: np.ndarray
    count: np.ndarray         # (B,)
    profile: Grid             # true surface offset towards the vehicle [m]
    patch: Grid               # patch index under each sample
    start_height: float

    def __post_init__(self):
        self._last = (self.count - 1)[:, None]
        self._rows = np.arange(len(self.count))
        self._rows3 = self._rows[:, None]

    @classmethod
    def from_surfaces(cls, surfaces: list[Surface], start_height: float) -> "Walls":
        b, p = len(surfaces), max(len(s.patches) for s in surfaces)
        friction, tilt = np.zeros((b, p)), np.zeros((b, p))
        centre, half = np.zeros((b, p, 3)), np.zeros((b, p, 3))
        length = max(s.length for s in surfaces)
        s_grid = np.arange(-LEAD_IN, length + LEAD_IN + GRID_DS, GRID_DS)
        prof = np.zeros((b, len(s_grid)))
        idx = np.zeros((b, len(s_grid)), dtype=np.intp)
        for i, s in enumerate(surfaces):
            a, n = s.arrays(), len(s.patches)
            boxes = patch_boxes(s, start_height)
            for j in range(p):
                k = min(j, n - 1)
                friction[i, j], tilt[i, j] = a["friction"][k], a["tilt"][k]
                centre[i, j], half[i, j] = boxes[k]["centre"], boxes[k]["half"]
            idx[i] = s.patch_index(s_grid)
            prof[i] = s.profile(s_grid)
        return cls(friction=friction, tilt=tilt, box_centre=centre, box_half=half,
                   box_cos=np.cos(-tilt), box_sin=np.sin(-tilt),
                   count=np.array([len(s.patches) for s in surfaces]),
                   profile=Grid(prof, -LEAD_IN, GRID_DS), patch=Grid(idx, -LEAD_IN, GRID_DS),
                   start_height=start_height)

    def tip_contact(self, ball_centre: np.ndarray, radius: float) -> dict[str, np.ndarray]:
        """Geometric gap between the ball (B, 3) and the wall, with the friction and inward
        normal of the nearest patch. Exact point-to-box distances to the patch under the
        ball and its two neighbours (the only ones a 2 cm ball can touch)."""
        i = self.patch.nearest(ball_centre[:, 2] - self.start_height)
        j = np.minimum(np.maximum(i[:, None] + _NEIGHBOURS, 0), self._last)   # (B, 3)
        rows, flat = self._rows3, self._rows
        rel = ball_centre[:, None, :] - self.box_centre[rows, j]                      # (B, 3, 3)
        c, s = self.box_cos[rows, j], self.box_sin[rows, j]
        local = np.abs(np.stack([c * rel[..., 0] - s * rel[..., 2], rel[..., 1],
                                 s * rel[..., 0] + c * rel[..., 2]], -1)) - self.box_half[rows, j]
        dist = np.sqrt((np.maximum(local, 0.0) ** 2).sum(-1)) + np.minimum(local.max(-1), 0.0)
        near = dist.argmin(-1)
        patch = j[flat, near]
        tilt = self.tilt[flat, patch]
        normal = np.zeros((len(flat), 3))
        normal[:, 0], normal[:, 2] = np.cos(tilt), np.sin(tilt)
        return {"gap": dist[flat, near] - radius, "patch": patch,
                "friction": self.friction[flat, patch], "normal": normal}

    def heights_ahead(self, s: np.ndarray, lookahead=LOOKAHEAD) -> np.ndarray:
        """True surface offset at distances ahead of s (B,) relative to that at s -> (B, H)."""
        prof = self.profile.nearest(s[:, None] + np.asarray(lookahead)[None, :])
        return prof - prof[:, :1]


def smoothed(grid: Grid, blend: float) -> Grid:
    """Box average of a profile over ``blend`` metres (the map's reference is continuous)."""
    w = max(1, int(round(blend / grid.ds)))
    if w == 1:
        return grid
    kernel = np.ones(w) / w
    pad = np.pad(grid.values, ((0, 0), (w // 2, w - 1 - w // 2)), mode="edge")
    return Grid(np.stack([np.convolve(row, kernel, mode="valid") for row in pad]), grid.s0, grid.ds)


def quintic(u: float) -> tuple[float, float, float]:
    """Smooth 0 -> 1 blend over u in [0, 1] and its first two derivatives in u."""
    u = min(max(u, 0.0), 1.0)
    return (10 * u**3 - 15 * u**4 + 6 * u**5, 30 * u**2 - 60 * u**3 + 30 * u**4,
            60 * u - 180 * u**2 + 120 * u**3)
