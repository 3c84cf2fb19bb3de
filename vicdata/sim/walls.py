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

    def __post_init__(self):
        self._rows = np.arange(self.values.shape[0])
        self._rows2 = self._rows[:, None]
        self._last = self.values.shape[1] - 1

    def index(self, s: np.ndarray) -> np.ndarray:
        u = np.minimum(np.maximum((s - self.s0) / self.ds + 0.5, 0.0), self._last)
        return u.astype(np.intp)

    def nearest(self, s: np.ndarray) -> np.ndarray:
        """Values at s (B,) or (B, K), nearest sample."""
        return self.values[self._rows if s.ndim == 1 else self._rows2, self.index(s)]

    def at(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Values (B, T) at path coordinates s (T,) shared by the batch (linear interpolation)
        and the slope of the sampled function there."""
        u = np.minimum(np.maximum((s - self.s0) / self.ds, 0.0), self.values.shape[1] - 1.000001)
        k = u.astype(np.intp)
        y0, y1 = self.values[:, k], self.values[:, k + 1]
        return y0 + (u - k) * (y1 - y0), (y1 - y0) / self.ds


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
        c, s = self.box_cos, self.box_sin
        zero, one = np.zeros_like(c), np.ones_like(c)
        rt = np.stack([np.stack([c, zero, -s], -1), np.stack([zero, one, zero], -1),
                       np.stack([s, zero, c], -1)], -2)                     # (B, P, 3, 3)
        normal = np.stack([np.cos(self.tilt), zero, np.sin(self.tilt)], -1)
        # one row per patch, so a step needs a single gather: R_box^T (9), centre (3),
        # half sizes (3), inward normal (3), friction (1)
        self._pack = np.concatenate([rt.reshape(*c.shape, 9), self.box_centre, self.box_half, normal,
                                     self.friction[..., None]], -1)
        self._last = (self.count - 1)[:, None]
        self._rows = np.arange(len(self.count))
        self._rows3 = self._rows[:, None]

    @classmethod
    def from_surfaces(cls, surfaces: list[Surface], start_height: float, patches: int | None = None,
                      length: float | None = None) -> "Walls":
        """``patches`` / ``length``: pad to this many patches and sample this path length (at
        least the batch's own), so batches of different walls have the same array sizes."""
        b, p = len(surfaces), max(len(s.patches) for s in surfaces)
        if patches is not None:
            if patches < p:
                raise ValueError(f"Walls: patches={patches} but a surface has {p}")
            p = patches
        friction, tilt = np.zeros((b, p)), np.zeros((b, p))
        centre, half = np.zeros((b, p, 3)), np.zeros((b, p, 3))
        longest = max(s.length for s in surfaces)
        if length is not None and length < longest:
            raise ValueError(f"Walls: length={length} but a surface is {longest} m long")
        length = longest if length is None else length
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

    def replace_rows(self, rows: np.ndarray, other: "Walls") -> None:
        """Rows ``rows`` become the walls of ``other`` (same patch count and grid)."""
        for name in ("friction", "tilt", "box_centre", "box_half", "box_cos", "box_sin", "count"):
            getattr(self, name)[rows] = getattr(other, name)
        self.profile.values[rows] = other.profile.values
        self.patch.values[rows] = other.patch.values
        self.__post_init__()

    def tip_contact(self, ball_centre: np.ndarray, radius: float) -> dict[str, np.ndarray]:
        """Geometric gap between the ball (B, 3) and the wall, with the friction and inward
        normal of the nearest patch. Exact point-to-box distances to the patch under the
        ball and its two neighbours (the only ones a 2 cm ball can touch)."""
        i = self.patch.nearest(ball_centre[:, 2] - self.start_height)
        j = np.minimum(np.maximum(i[:, None] + _NEIGHBOURS, 0), self._last)   # (B, 3)
        flat = self._rows
        box = self._pack[self._rows3, j]                                        # (B, 3, 19)
        rel = ball_centre[:, None, :] - box[..., 9:12]
        # ball centre in each candidate box's frame: R_box^T (c - centre), R_box = R_y(-tilt)
        local = np.abs((box[..., :9].reshape(-1, 3, 3, 3) @ rel[..., None])[..., 0]) - box[..., 12:15]
        outside = np.maximum(local, 0.0)
        dist = np.sqrt((outside * outside).sum(-1)) + np.minimum(local.max(-1), 0.0)
        near = dist.argmin(-1)
        best = box[flat, near]
        return {"gap": dist[flat, near] - radius, "patch": j[flat, near],
                "friction": best[:, 18], "normal": best[:, 15:18]}

    def heights_ahead(self, s: np.ndarray, lookahead=LOOKAHEAD) -> np.ndarray:
        """True surface offset at distances ahead of s (B,) relative to that at s -> (B, H)."""
        return self.ahead(s, lookahead)[0]

    def friction_ahead(self, s: np.ndarray, lookahead=LOOKAHEAD) -> np.ndarray:
        """True friction coefficient of the patch at distances ahead of s (B,) -> (B, H)."""
        return self.ahead(s, lookahead)[1]

    def ahead(self, s: np.ndarray, lookahead=LOOKAHEAD) -> tuple[np.ndarray, np.ndarray]:
        """(heights, friction) ahead of s (B,), each (B, H), from one gather index (the profile
        and patch grids share their sampling)."""
        k = self.profile.index(s[:, None] + np.asarray(lookahead)[None, :])
        prof = self.profile.values[self._rows3, k]
        idx = self.patch.values[self._rows3, k]
        return prof - prof[:, :1], self.friction[self._rows3, np.minimum(idx, self._last)]


def smoothed(grid: Grid, blend: float) -> Grid:
    """The profile averaged with a triangular kernel of total width ``blend`` (a box of half
    the width applied twice), so the map's slope is continuous and its curvature finite: the
    reference then has a bounded acceleration feed-forward across steps."""
    w = max(1, int(round(0.5 * blend / grid.ds)))
    if w == 1:
        return grid
    kernel = np.ones(w) / w
    values = grid.values
    for _ in range(2):
        pad = np.pad(values, ((0, 0), (w // 2, w - 1 - w // 2)), mode="edge")
        values = np.stack([np.convolve(row, kernel, mode="valid") for row in pad])
    return Grid(values, grid.s0, grid.ds)


def quintic(u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Smooth 0 -> 1 blend over u in [0, 1] and its first two derivatives in u."""
    u = np.minimum(np.maximum(u, 0.0), 1.0)
    return (10 * u**3 - 15 * u**4 + 6 * u**5, 30 * u**2 - 60 * u**3 + 30 * u**4,
            60 * u - 180 * u**2 + 120 * u**3)
