"""What the study trains and evaluates (``vicdata study``): its config and names."""
from __future__ import annotations

from typing import ClassVar

from dataclasses import dataclass, field

from vicdata.config import COUNT, SEED, check_ranges
from vicdata.errors import VicdataError
from vicdata.sim import sensors

FAMILIES = ("flat", "step", "rock")
HELDOUT = tuple(f"heldout-{f}" for f in FAMILIES)

FLIGHT_LIKE = sensors.FLIGHT_LIKE
"""The flight-like model of ``vicdata.flight.synth`` as simulator overrides (one definition:
``vicdata.sim.sensors``)."""


@dataclass(frozen=True)
class StudyConfig:
    """What the study trains and evaluates; saved beside its results."""

    episodes: int = 16
    """Evaluation episodes per controller and held-out suite (each suite has 16 walls, so
    every episode is on a wall of its own)."""
    seed: int = 0
    workers: int = 2
    executor: str = "local"
    """``local`` (``workers`` processes) or ``ray``: dataset generation and the evaluations run
    as Ray tasks, training on this machine (it reads the datasets written here); the results do
    not depend on it."""
    ray_address: str | None = None
    ppo_steps: int = 3_000_000
    """RL environment steps of BC + PPO (the fine-tuning budget: >= 3e6). Direct RL gets these plus
    every step the teacher labelled for BC + PPO's parent (its dataset and DAgger rollouts): the
    equal budget of (c), in simulator steps."""
    eval_every: int = 500_000
    curve_episodes: int = 12
    """Fixed episodes per learning-curve point (spread over the families): on ``select_surfaces``
    for BC + PPO and direct RL (where their checkpoint is chosen), on the training surfaces for
    the RL teacher (which keeps its last policy)."""
    select_surfaces: str = "val-flat+val-step+val-rock"
    """Where BC + PPO and direct RL choose their checkpoint (the same rule for both): validation
    walls, disjoint from the held-out suites reported."""
    rl_teacher_steps: int = 3_000_000
    """RL environment steps of the privileged RL teacher of (c) (``vicdata train-teacher``); 0: none."""
    ppo_surfaces: str = "train-flat+train-step+train-rock"
    all_dataset: str = "train-all"
    noisy_dataset: str = "train-all-noisy"
    family_datasets: dict = field(default_factory=lambda: {f: f"train-{f}" for f in FAMILIES})
    features: str = "paper6-force"
    """The shipped student's recipe (``models/bc-force-all/README.md``): the study's six signals
    unfiltered plus the two slow flat-vs-uneven statistics of the normal force (``paper6-rough``
    adds a third, the squared pitch rate), the 0.85-expectile on k_l and 0.7 on frames
    of flat walls (chosen on validation walls over 0.8 everywhere and over MSE), 8 DAgger rounds;
    the ablation (d) is its low-pass twin. (The candidates ``paper6-towers`` with
    ``bc_k_l_inputs`` and 0.5 on flat, ``paper6-memory`` with ``MEMORY_K_L`` and flat weight 2,
    and ``paper6-motion`` with ``MOTION_K_L`` and flat weight 4 do not ship:
    ``research/candidates/``.)"""
    bc_hidden: tuple[int, ...] = (32, 32, 32)
    """The MLP's widths (``BCConfig.hidden``; with ``bc_k_l_inputs``, half of each per gain)."""
    bc_k_l_inputs: tuple[str, ...] | None = None
    """The features k_l's tower reads (``BCConfig.k_l_inputs``; the ``paper6-towers`` candidate's:
    ``vicdata.features.catalogue.k_l_inputs("paper6-towers")``); None: one network over every feature (shipped)."""
    bc_epochs: int = 80
    bc_batch_size: int = 1024
    bc_patience: int = 10
    bc_loss: str = "expectile"
    bc_expectile: tuple[float, float] = (0.85, 0.5)
    bc_expectile_flat: tuple[float, float] | None = (0.7, 0.5)
    """tau (k_l, k_a) on frames of flat walls (``BCConfig.expectile_flat``); None: ``bc_expectile``."""
    bc_expectile_rough: tuple[float, float] | None = None
    """tau (k_l, k_a) on frames of walls with tilted patches, the rock-like ones
    (``BCConfig.expectile_rough``); None: ``bc_expectile``."""
    bc_flat_weight: float = 1.0
    """Loss weight of frames of flat walls (``BCConfig.flat_weight``)."""
    bc_seeds: tuple[int, ...] = (1, 2)
    """Training seeds of the shipped recipe besides ``seed``: each is trained on ``all_dataset``,
    evaluated on the held-out suites and judged by the criterion beside the student of ``seed``
    (a recipe, not one lucky fit, is what ships); empty: one seed."""
    dagger: int = 8
    """DAgger rounds after each student's first fit (the recipe of the shipped student); 0: plain BC."""
    dagger_episodes: int = 19
    dagger_rollout: str = "raw"
    """What DAgger's rollouts execute (``BCConfig.dagger_rollout``): the shipped student's recipe
    (raw network output; the deployed command, tried on validation walls, is not better:
    research/README.md)."""
    lerobot_policies: tuple[str, ...] = ("act", "diffusion")
    """LeRobot policy types of (g), trained with ``lerobot-train`` on the MLP's teacher data
    (CPU configurations: ``vicdata.study.lerobot_stage.LEROBOT_ARGS``); empty: no (g)."""
    lerobot_features: str = "paper6-force"
    """``observation.state`` of (g)'s LeRobot training copy: the inputs of the MLP student they were
    compared with when they were trained; the same teacher episodes as the MLP's."""
    lerobot_steps: int = 3000
    lerobot_batch_size: int = 64
    shipped: str = ""
    """A model directory to evaluate as the fine-tuned student instead of training one."""

    ranges: ClassVar[dict[str, str]] = dict(episodes=COUNT, seed=SEED, workers="[1, 1024]", ppo_steps="[1, 1e10]",
                                            eval_every="[0, 1e10]", curve_episodes=COUNT,
                                            rl_teacher_steps="[0, 1e10]", bc_hidden="[1, 65536]",
                                            bc_epochs="[1, 1000000]", bc_batch_size="[1, 1e8]",
                                            bc_patience="[1, 1000000]", bc_seeds=SEED, bc_expectile="[0, 1]",
                                            bc_expectile_flat="[0, 1]", bc_expectile_rough="[0, 1]", bc_flat_weight="(0, 1e6]",
                                            dagger="[0, 1000]", dagger_episodes=COUNT, lerobot_steps="[1, 1e8]",
                                            lerobot_batch_size="[1, 1000000]")
    """Each numeric field's range (:func:`vicdata.config.parse_range`), checked at construction."""

    def __post_init__(self):
        check_ranges(self, **self.ranges)
        if not isinstance(self.family_datasets, dict) or set(self.family_datasets) - set(FAMILIES):
            raise VicdataError(f"--family-datasets {self.family_datasets!r}: expected a mapping of "
                               f"{', '.join(FAMILIES)} (some or all) to catalogue datasets")


TWINS = {"paper6-rough": "paper6-rough-lowpass", "paper6-force": "paper6-force-lowpass",
         "paper6-towers": "paper6-towers-lowpass", "paper6-memory": "paper6-memory-lowpass",
         "paper6-motion": "paper6-motion-lowpass"}
"""Named twins of the low-pass ablation that do not follow ``X`` <-> ``X-nolowpass``."""


def lowpass_twin(features: str) -> str:
    """The feature set of the low-pass ablation: ``X`` <-> ``X-nolowpass`` (or ``TWINS``)."""
    back = {v: k for k, v in TWINS.items()}
    if features in TWINS or features in back:
        return TWINS.get(features) or back[features]
    return features.removesuffix("-nolowpass") if features.endswith("-nolowpass") else f"{features}-nolowpass"


def _unfiltered(features: str) -> bool:
    return features.endswith("-nolowpass") or features in TWINS


def seed_label(seed: int) -> str:
    """The study's label of the shipped recipe trained at another seed."""
    return f"BC, seed {seed}"


def twin_label(cfg: StudyConfig) -> str:
    return "BC, low-pass inputs" if _unfiltered(cfg.features) else "BC, no low-pass"
