import os

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from vicdata.config import SimConfig  # noqa: E402
from vicdata.surfaces import parse_surfaces  # noqa: E402


def flat_wall(mu: float, length: float = 3.0):
    return parse_surfaces(f"name: flat-{mu}\npatches:\n- {{length: {length}, friction: {mu}}}\n")[0]


@pytest.fixture
def nominal() -> SimConfig:
    """The default configuration without per-episode randomisation."""
    return SimConfig().replace(randomisation=dict(enabled=False))


def window(table, t0, t1):
    m = (table["time"] >= t0) & (table["time"] < t1)
    return table[m]


__all__ = ["flat_wall", "window", "np"]
