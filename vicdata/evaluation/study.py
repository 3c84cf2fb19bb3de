"""The study's claims as one command: ``vicdata eval --study`` (issue 6).

Every step writes into ``out/work`` and is skipped when its result is already there, so an
interrupted study resumes; ``out/STUDY.md`` and the figures in ``out/study/`` are rewritten from
the results at the end. The comparisons:

(a) tilt on high-friction patches, learned vs constant (held-out flat walls);
(b) the learned policy vs all nine constant-gain controllers on rock-like walls;
(c) BC vs BC + PPO vs direct RL at an equal environment-step budget (learning curves);
(d) the low-pass ablation: the student trained with and without filtered inputs;
(e) noise-free vs noisy training, evaluated on the flight-like model (lag actuator, rotor
    vibration, F/T bias drift: the model of ``vicdata synth-flights``);
(f) one student trained on all surface families vs one per family.
"""
from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from vicdata.errors import VicdataError
from vicdata.evaluation.metrics import TRACKING
from vicdata.evaluation.paired import dominated_by, return_sentence

FAMILIES = ("flat", "step", "rock")
HELDOUT = tuple(f"heldout-{f}" for f in FAMILIES)

FLIGHT_LIKE = {"actuator": {"model": "lag", "lag_s": 0.03, "force_rate": 400.0, "torque_rate": 60.0},
               "task": {"ft_noise": [0.05, 0.004], "imu_noise": [0.05, 0.004], "ft_vibration": 0.15,
                        "imu_vibration": 0.6, "ft_bias_walk": 0.03}}
"""The flight-like model of ``vicdata.flight.synth`` expressed as simulator overrides."""


@dataclass(frozen=True)
class StudyConfig:
    """What the study trains and evaluates; saved beside its results."""

    episodes: int = 8
    """Evaluation episodes per controller and held-out suite."""
    seed: int = 0
    workers: int = 2
    ppo_steps: int = 60_000
    """Environment steps for BC + PPO and for direct RL (the equal budget of (c))."""
    eval_every: int = 10_000
    curve_episodes: int = 12
    """Fixed training-surface episodes per learning-curve point (spread over the families)."""
    ppo_surfaces: str = "train-flat+train-step+train-rock"
    all_dataset: str = "train-all"
    noisy_dataset: str = "train-all-noisy"
    family_datasets: dict = field(default_factory=lambda: {f: f"train-{f}" for f in FAMILIES})
    features: str = "paper6-nolowpass"
    """The shipped student's recipe (chosen on training walls, eval/README.md): the study's six
    signals unfiltered, L1 loss, 8 DAgger rounds; the ablation (d) is its low-pass twin."""
    bc_epochs: int = 80
    bc_batch_size: int = 1024
    bc_patience: int = 10
    bc_loss: str = "l1"
    dagger: int = 8
    """DAgger rounds after each student's first fit (the recipe of the shipped student); 0: plain BC."""
    dagger_episodes: int = 19
    shipped: str = ""
    """A model directory to evaluate as the fine-tuned student instead of training one."""


class Study:
    def __init__(self, cfg: StudyConfig, out: str | Path, progress: bool = True):
        self.cfg, self.out, self.progress = cfg, Path(out), progress
        self.work = self.out / "work"
        self.figs = self.out / "study"
        self.log: list[str] = []

    # -- steps ---------------------------------------------------------------------------
    def say(self, text: str) -> None:
        self.log.append(text)
        print(f"[study] {text}", flush=True)

    def dataset(self, recipe: str) -> str:
        """A catalogue dataset, generated from its recipe unless it already is."""
        from vicdata.data.generate import GenerateConfig, generate
        from vicdata.data.load import read_recipe, vicdata_home

        path = vicdata_home() / "datasets" / recipe
        spec = dict(read_recipe(recipe)["generate"])
        t0 = time.perf_counter()
        generate(GenerateConfig(**spec, workers=self.cfg.workers), path, progress=self.progress)
        self.say(f"dataset {recipe}: {path} ({time.perf_counter() - t0:.0f} s)")
        return str(path)

    def train(self, jobs: dict[str, tuple]) -> dict[str, Path]:
        """Train the models named in ``jobs`` that are not cached yet, ``workers`` at a time
        (one process and one torch thread each); ``jobs[name] = (kind, *args)`` with kind
        ``bc`` (dataset, features, dagger rounds) or ``rl`` (parent model, from scratch)."""
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        paths = {name: self.work / "models" / name for name in jobs}
        todo = [n for n in jobs if not (paths[n] / "model.safetensors").is_file()]
        if todo:
            ctx = multiprocessing.get_context("spawn")
            with ProcessPoolExecutor(max_workers=max(1, min(self.cfg.workers, len(todo))), mp_context=ctx) as pool:
                futures = {n: pool.submit(_train_job, self.cfg, jobs[n], str(paths[n])) for n in todo}
                for n, fut in futures.items():
                    self.say(f"{_describe(jobs[n])} {n}: {fut.result():.0f} s")
        return paths

    def evaluate(self, name: str, policies: list[str], sim: dict | None = None) -> pd.DataFrame:
        from vicdata.evaluation.run import EvalConfig, evaluate

        out = self.work / "eval" / name
        if not (out / "metrics.csv").is_file():
            cfg = EvalConfig(policies=tuple(policies), surfaces=HELDOUT, episodes=self.cfg.episodes,
                             seed=self.cfg.seed, workers=self.cfg.workers, sim=sim or {}, rollouts=False)
            evaluate(cfg, out, progress=self.progress)
            self.say(f"evaluation {name}: {out}")
        return pd.read_csv(out / "metrics.csv", keep_default_na=False, na_values=[""])

    # -- the whole study -----------------------------------------------------------------
    def run(self) -> Path:
        cfg = self.cfg
        t0 = time.perf_counter()
        self.work.mkdir(parents=True, exist_ok=True)
        self.figs.mkdir(parents=True, exist_ok=True)
        (self.out / "study.json").write_text(json.dumps(dataclasses.asdict(cfg), indent=1))
        data_all = self.dataset(cfg.all_dataset)
        fams = {f: self.dataset(d) for f, d in cfg.family_datasets.items()}
        data_noisy = self.dataset(cfg.noisy_dataset)
        # every student is trained the same way (BC + cfg.dagger DAgger rounds) except the
        # plain-BC row; the models train workers-at-a-time, then the two RL runs
        bc = self.train({"bc-all": ("bc", data_all, cfg.features, cfg.dagger),
                         "bc-all-nodagger": ("bc", data_all, cfg.features, 0),
                         "bc-all-twin": ("bc", data_all, lowpass_twin(cfg.features), cfg.dagger),
                         "bc-all-noisy": ("bc", data_noisy, cfg.features, cfg.dagger),
                         **{f"bc-{f}": ("bc", d, cfg.features, cfg.dagger) for f, d in fams.items()}})
        rl = self.train({**({} if cfg.shipped else {"ppo-all": ("rl", str(bc["bc-all"]), False)}),
                         "rl-scratch": ("rl", str(bc["bc-all"]), True)})
        bc_all, twin, noisy, plain = bc["bc-all"], bc["bc-all-twin"], bc["bc-all-noisy"], bc["bc-all-nodagger"]
        fam = {f: bc[f"bc-{f}"] for f in fams}
        ppo_all = Path(cfg.shipped) if cfg.shipped else rl["ppo-all"]
        scratch = rl["rl-scratch"]
        names = {str(ppo_all): "BC + PPO", str(bc_all): "BC", str(scratch): "direct RL",
                 str(plain): "BC, no DAgger", str(twin): twin_label(cfg), str(noisy): "BC, noisy training",
                 **{str(p): f"BC, {f} only" for f, p in fam.items()}}
        main = self.evaluate("heldout", ["grid", "teacher", str(ppo_all), str(bc_all), str(plain), str(scratch),
                                         str(twin)]
                             + [str(p) for p in fam.values()])
        flight = self.evaluate("heldout-flight-like", [str(bc_all), str(noisy), str(twin), "constant:0,0.5"],
                               sim=FLIGHT_LIKE)
        for t in (main, flight):
            t["controller"] = [names.get(s, p) for s, p in zip(t["policy_spec"], t["policy"])]
        curves = {label: pd.read_csv(d / "learning_curve.csv") for label, d in
                  (("BC + PPO", ppo_all), ("direct RL", scratch)) if (d / "learning_curve.csv").is_file()}
        text = write_study(main, flight, curves, cfg, self.figs, self.out,
                           minutes=(time.perf_counter() - t0) / 60, log=self.log)
        (self.out / "STUDY.md").write_text(text)
        self.say(f"wrote {self.out / 'STUDY.md'} and {self.figs}/ in {(time.perf_counter() - t0) / 60:.1f} min")
        return self.out / "STUDY.md"


# -- the report ------------------------------------------------------------------------------
def _means(table: pd.DataFrame, cols) -> pd.DataFrame:
    return table.groupby(["surface_family", "controller"], sort=False)[list(cols)].mean()


def _md(df: pd.DataFrame, fmt: dict) -> str:
    cols = list(df.columns)
    lines = ["| " + " | ".join([df.index.name or ""] + cols) + " |", "|---" * (len(cols) + 1) + "|"]
    for idx, row in df.iterrows():
        cells = [v if isinstance(v, str) else fmt.get(c, "{:.3g}").format(v) for c, v in row.items()]
        lines.append("| " + " | ".join([str(idx)] + cells) + " |")
    return "\n".join(lines)


def write_study(main, flight, curves, cfg, figs: Path, out: Path, minutes: float, log: list[str]) -> str:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from vicdata.plotting import _save

    figs.mkdir(parents=True, exist_ok=True)
    rel = lambda p: Path(p).relative_to(out).as_posix()  # noqa: E731
    consts = [c for c in main["controller"].unique() if c.startswith("const")]
    learned = "BC + PPO"
    keys = ["reward", "position_rmse_m", "attitude_rmse_deg", "high_friction_pitch_deg", "out_of_contact_s", "contact_loss_s",
            "gain_smoothness", "unstable"]
    m = _means(main, keys)
    fmt = {"position_rmse_m": "{:.4f}", "attitude_rmse_deg": "{:.2f}", "high_friction_pitch_deg": "{:.2f}",
           "out_of_contact_s": "{:.3f}", "reward": "{:.1f}", "gain_smoothness": "{:.3f}", "unstable": "{:.2f}"}
    lines = ["# The study, reproduced", "",
             "Regenerate everything on this page (datasets, students, fine-tuning, evaluations, figures) with",
             "", "```", "vicdata eval --study --out eval" + (f" --shipped {cfg.shipped}" if cfg.shipped else ""),
             "```", "",
             f"Config: `{json.dumps(dataclasses.asdict(cfg))}`. Held-out suites: {', '.join(HELDOUT)} "
             f"({cfg.episodes} episodes per controller and suite, the same seeds for every controller). "
             f"Every student is the study's MLP on `{cfg.features}` inputs (unless its row says otherwise), "
             f"trained by behaviour cloning of the privileged teacher plus {cfg.dagger} DAgger rounds of "
             f"{cfg.dagger_episodes} episodes on its dataset's surfaces; "
             + (f"'BC + PPO' is the shipped fine-tuned student `{cfg.shipped}` (`--shipped`; its BC parent "
                "follows the same recipe, trained on its own, see its model card). " if cfg.shipped
                else "'BC + PPO' fine-tunes 'BC'. ")
             + f"Whole run: {minutes:.1f} min on this machine. Metrics: `eval/README.md`.", ""]

    # (a) tilt on high-friction patches
    a = m["high_friction_pitch_deg"].unstack(0)[list(HELDOUT)]
    fig, ax = plt.subplots(figsize=(9, 3.6))
    order = [learned, "teacher"] + consts
    a = a.reindex([c for c in order if c in a.index])
    x = np.arange(len(a))
    for k, fam in enumerate(HELDOUT):
        ax.bar(x + (k - 1) * 0.27, a[fam], 0.27, label=fam)
    ax.set_xticks(x, [c.replace("const ", "").replace(" k_l / ", "/") for c in a.index], rotation=30, ha="right")
    ax.set_ylabel(r"mean |pitch| on $\mu \geq 0.4$ [deg]")
    ax.legend()
    fa = _save(fig, figs / "a_high_friction_tilt.png", "(a) tilt on high-friction patches")
    best_const = a.loc[consts].min()
    lines += ["## (a) Tilt on high-friction patches, learned vs constant", "",
              f"![(a)]({rel(fa)})", "", _md(a.T.rename_axis("suite"), {c: "{:.2f}" for c in a.index}), "",
              "Learned / best constant: " + ", ".join(
                  f"{fam} {a.loc[learned, fam]:.2f}° / {best_const[fam]:.2f}° ({a.loc[learned, fam] / best_const[fam]:.2f}×)"
                  for fam in HELDOUT) + ". (The study: 1.3° learned vs 4.9° baseline.)", ""]

    # (b) rock: learned vs the nine constants
    rock = m.loc["heldout-rock"]
    rows = rock.reindex([learned, "teacher"] + consts)
    rock_rows = main[main["surface_family"] == "heldout-rock"]
    dom = dominated_by(rock_rows, learned, TRACKING, consts, by="controller")
    from vicdata.plotting import plot_eval_scatter
    sub = main[main["controller"].isin([learned] + consts)].copy()
    sub["policy"] = sub["controller"]
    fb = plot_eval_scatter(sub, figs / "b_scatter.png")
    lines += ["## (b) The learned policy vs all nine constant gains on rock-like walls", "",
              f"![(b)]({rel(fb)})", "", _md(rows[keys].rename_axis("heldout-rock"), fmt), "",
              f"On heldout-rock the fine-tuned student has {return_sentence(rock_rows, learned, consts, by='controller')}; "
              f"dominated in (position RMSE, attitude RMSE, contact lost; paired intervals) by: "
              f"{', '.join(dom) if dom else 'none'}. Differences are paired per episode (same wall, same seed), "
              "± their 95 % interval; \"tied\" where it holds zero. "
              "The scatter shows every held-out family (one point per controller and family).", ""]
    for fam in HELDOUT:
        rows_f = main[main["surface_family"] == fam]
        d = dominated_by(rows_f, learned, TRACKING, consts, by="controller")
        lines.append(f"- {fam}: {return_sentence(rows_f, learned, consts, by='controller')}; "
                     f"dominated by: {', '.join(d) or 'none'}; unstable episodes: "
                     f"{int(rows_f[rows_f.controller == learned].unstable.sum())}.")
    lines.append("")

    # (c) learning curves
    fig, ax = plt.subplots(figsize=(7, 3.6))
    for label, c in curves.items():
        ax.plot(c["timesteps"], c["return"], "o-", label=label)
    if "BC + PPO" in curves:
        ax.axhline(curves["BC + PPO"]["return"].iloc[0], color="0.5", ls="--", label="BC (start of fine-tuning)")
    ax.set_xlabel("environment steps")
    ax.set_ylabel(f"mean return ({cfg.curve_episodes} fixed training-surface episodes)")
    ax.legend()
    fc = _save(fig, figs / "c_learning_curves.png", "(c) BC vs BC + PPO vs direct RL")
    c3 = m.loc[:, "reward"].unstack(0).reindex(["BC, no DAgger", "BC", "BC + PPO", "direct RL"])[list(HELDOUT)]
    c3 = c3.dropna(how="all")
    from vicdata.config import SimConfig
    dagger_steps = cfg.dagger * cfg.dagger_episodes * SimConfig().task.n_steps
    lines += ["## (c) BC vs BC + PPO vs direct RL at an equal budget", "",
              f"![(c)]({rel(fc)})", "",
              f"Both RL runs get {cfg.ppo_steps} environment steps on {cfg.ppo_surfaces} (reward only); "
              f"direct RL starts from random weights. 'BC' is behaviour cloning plus {cfg.dagger} DAgger rounds of "
              f"{cfg.dagger_episodes} episodes (≈ {dagger_steps} student steps labelled by the teacher, no reward); "
              "'BC, no DAgger' clones the dataset only. Held-out returns:", "",
              _md(c3.rename_axis("controller"), {f: "{:.1f}" for f in HELDOUT}), ""]

    # (d) low-pass ablation and (f) one vs per family: tables
    d4 = m.reindex(["BC", twin_label(cfg)], level=1)[["reward", "attitude_rmse_deg", "high_friction_pitch_deg",
                                                         "gain_smoothness", "unstable"]]
    fd = _bars(plt, m, ["BC", twin_label(cfg)], "reward", figs / "d_lowpass.png", "(d) low-pass ablation: return")
    lines += ["## (d) Low-pass ablation", "",
              f"Both students clone the same teacher data the same way; 'BC' reads `{cfg.features}`, "
              f"'{twin_label(cfg)}' reads `{lowpass_twin(cfg.features)}` (the same signals "
              + ("with the 5 Hz first-order low-pass). " if cfg.features.endswith("-nolowpass")
                 else "with every cutoff at 0, i.e. unfiltered). ")
              + "Gain smoothness is the mean |change of the applied gains| per second.", "",
              f"![(d)]({rel(fd)})", "", _md(d4.reset_index(level=1).rename_axis("suite"), fmt), ""]

    fam_rows = []
    for f in FAMILIES:
        suite = f"heldout-{f}"
        for who in ("BC", f"BC, {f} only"):
            r = m.loc[(suite, who)]
            fam_rows.append({"suite": suite, "student": who, **{k: r[k] for k in ("reward", "attitude_rmse_deg",
                                                                                  "out_of_contact_s", "unstable")}})
    f6 = pd.DataFrame(fam_rows).set_index("suite")
    ff = _bars(plt, m, ["BC"] + [f"BC, {f} only" for f in FAMILIES], "reward", figs / "f_families.png",
               "(f) one student for all families vs one per family: return")

    # (e) flight-like
    fl = _means(flight, keys)
    e5 = fl[["reward", "attitude_rmse_deg", "high_friction_pitch_deg", "out_of_contact_s", "unstable"]]
    fe = _bars(plt, fl, list(flight["controller"].unique()), "reward", figs / "e_flight_like.png",
               "(e) evaluated on the flight-like model: return")
    lines += ["## (e) Noise-free vs noisy training, evaluated on the flight-like model", "",
              "Evaluation sim: " + f"`{json.dumps(FLIGHT_LIKE)}` — the lag + rate-limited actuator, rotor vibration "
              "and F/T bias drift of `vicdata synth-flights`. The noise-free student trained on the default sim "
              f"(`{cfg.all_dataset}`), the noisy one on `{cfg.noisy_dataset}` (the same sensor noise during training).", "",
              f"![(e)]({rel(fe)})", "", _md(e5.reset_index(level=1).rename_axis("suite"), fmt), "",
              "## (f) One student on all surface families vs one per family", "",
              f"![(f)]({rel(ff)})", "", _md(f6, fmt), "",
              "## Log", ""] + [f"- {t}" for t in log] + [""]
    return "\n".join(lines)


def _bars(plt, means: pd.DataFrame, who: list[str], key: str, path: Path, title: str) -> Path:
    from vicdata.plotting import _save

    table = means[key].unstack(0)
    table = table.reindex([w for w in who if w in table.index])
    fig, ax = plt.subplots(figsize=(7, 3.4))
    x = np.arange(table.shape[1])
    width = 0.8 / max(1, len(table))
    for k, (name, row) in enumerate(table.iterrows()):
        ax.bar(x + (k - (len(table) - 1) / 2) * width, row.values, width, label=name)
    ax.set_xticks(x, table.columns)
    ax.set_ylabel(key)
    ax.legend(fontsize=8)
    return _save(fig, path, title)


def lowpass_twin(features: str) -> str:
    """The feature set of the low-pass ablation: ``X`` <-> ``X-nolowpass``."""
    return features.removesuffix("-nolowpass") if features.endswith("-nolowpass") else f"{features}-nolowpass"


def twin_label(cfg: StudyConfig) -> str:
    return "BC, low-pass inputs" if cfg.features.endswith("-nolowpass") else "BC, no low-pass"


def _describe(job: tuple) -> str:
    if job[0] == "bc":
        return f"BC{f' + DAgger {job[3]}' if job[3] else ''} ({job[2]}) on {Path(job[1]).name}:"
    return f"{'direct RL' if job[2] else 'BC + PPO'} from {Path(job[1]).name}:"


def _train_job(cfg: StudyConfig, job: tuple, out: str) -> float:
    """One study model (runs in a worker process): returns its wall time [s]."""
    import torch

    torch.set_num_threads(1)
    t0 = time.perf_counter()
    if job[0] == "bc":
        from vicdata.learn.bc import BCConfig, train_bc
        _, dataset, features, rounds = job
        train_bc(BCConfig(dataset=dataset, features=features, seed=cfg.seed, epochs=cfg.bc_epochs,
                          batch_size=cfg.bc_batch_size, patience=cfg.bc_patience, loss=cfg.bc_loss, dagger=rounds,
                          dagger_episodes=cfg.dagger_episodes), out, progress=False)
    else:
        from vicdata.learn.finetune import FinetuneConfig, finetune
        _, parent, scratch = job
        finetune(FinetuneConfig(policy=parent, surfaces=cfg.ppo_surfaces, steps=cfg.ppo_steps, seed=cfg.seed,
                                from_scratch=scratch), out, eval_every=cfg.eval_every,
                 eval_episodes=cfg.curve_episodes, progress=False)
    return time.perf_counter() - t0


def run_study(cfg: StudyConfig, out: str | Path, progress: bool = True) -> Path:
    if cfg.episodes < 1:
        raise VicdataError(f"--episodes {cfg.episodes}: must be >= 1")
    return Study(cfg, out, progress).run()
