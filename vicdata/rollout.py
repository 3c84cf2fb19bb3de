"""``vicdata rollout``: one closed-loop episode of a policy (``teacher``, ``constant:KL,KA``, a model
directory or ``lerobot:CHECKPOINT_DIR``) in the dm_control environment -> table + plot."""
from __future__ import annotations

from typing import ClassVar

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from vicdata import outputs
from vicdata.config import SEED, SimConfig, check_ranges
from vicdata.data.publish import staged_dataset
from vicdata.policies.base import Policy
from vicdata.policies.factory import parse_policy
from vicdata.sim.batched import own_gains
from vicdata.sim.table import step_table
from vicdata.surfaces import Surface, load_surfaces
from vicdata.surfaces.spec import SurfaceError
from vicdata.sim.wallslide import load
from vicdata.plotting import plot_rollout


@dataclass(frozen=True)
class RolloutConfig:
    """What ``vicdata rollout`` runs."""

    policy: str
    """``teacher``, ``constant:KL,KA``, a model directory or ``lerobot:CHECKPOINT_DIR``."""
    surfaces: str = "eval-3patch"
    """Suite name or surface spec file."""
    seed: int = 0
    """Episode seed (randomisation)."""
    surface_index: int = 0
    """Which surface of the suite/file."""

    ranges: ClassVar[dict[str, str]] = dict(seed=SEED, surface_index="[0, 1000000]")
    """Each numeric field's range (:func:`vicdata.config.parse_range`), checked at construction."""

    def __post_init__(self):
        check_ranges(self, **self.ranges)


def run_episode(policy: Policy, surfaces: list[Surface], seed: int, surface_index: int = 0,
                cfg: SimConfig | None = None) -> tuple[dict[str, np.ndarray], bool]:
    """One episode in the dm_control environment; per-step records (T, ...) and ``terminated``.

    Each record holds the observation the policy acted on, its action and the reward that
    followed."""

    cfg = cfg or SimConfig()
    env = load(surfaces, cfg=cfg)
    env.task.set_next_episode(seed, surface_index)
    ts = env.reset()
    rows: list[dict] = []
    while not ts.last():
        obs = {k: np.asarray(v)[None] for k, v in ts.observation.items()}
        action = np.asarray(policy.act(obs), dtype=np.float64)[0]
        applied = own_gains(policy)
        env.task.applied_gains = None if applied is None else applied[0]
        ts = env.step(action)
        row = {k: v[0] for k, v in obs.items()}
        row["action"] = action
        row["reward"] = ts.reward
        rows.append(row)
    steps = {k: np.stack([np.asarray(r[k]) for r in rows]) for k in rows[0]}
    return steps, bool(ts.discount == 0.0)


@dataclass
class RolloutResult:
    table: pd.DataFrame
    terminated: bool
    policy: str
    surface: Surface
    paths: dict[str, Path]


def rollout(config: RolloutConfig, out: Path, cfg: SimConfig | None = None, overwrite: bool = False) -> RolloutResult:
    """Check the inputs, run the episode, write ``rollout.parquet``, ``rollout.png`` and
    ``rollout.json`` (this config, the simulation config and the episode's randomisation) to
    ``out`` (a rollout vicdata wrote there before is replaced only with ``overwrite``)."""

    cfg = cfg or SimConfig()
    outputs.claim(out, "rollout", overwrite, inputs=[*config.surfaces.split("+"), config.policy])
    policy = parse_policy(config.policy)
    surfaces = load_surfaces(config.surfaces)
    if not 0 <= config.surface_index < len(surfaces):
        raise SurfaceError(f"surface_index {config.surface_index}: {config.surfaces} holds "
                           f"{len(surfaces)} surface(s)")
    surface = surfaces[config.surface_index]
    steps, terminated = run_episode(policy, surfaces, config.seed, config.surface_index, cfg)
    table = step_table(steps, cfg)
    out = Path(out)
    names = {"table": "rollout.parquet", "plot": "rollout.png", "config": "rollout.json"}
    with staged_dataset(out, kind="rollout") as final:
        final.mkdir(parents=True)
        table.to_parquet(final / names["table"], index=False)
        plot_rollout(table, surface, f"{policy.name} on {surface.name} (seed {config.seed})", final / names["plot"])
        (final / names["config"]).write_text(json.dumps({
            "rollout": dataclasses.asdict(config), "surface": surface.name, "terminated": terminated,
            "sim": cfg.to_dict()}, indent=2))
    paths = {k: out / v for k, v in names.items()}
    return RolloutResult(table, terminated, policy.name, surface, paths)
