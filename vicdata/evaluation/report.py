"""Evaluation outputs: ``summary.md`` (the table a paper would print), ``scatter.png``,
``histories.png`` (one episode, every controller) and the rollouts as a dataset."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from vicdata.evaluation.metrics import CONTACT_FLOOR_N, HIGH_FRICTION, TRACKING, mean_ci
from vicdata.evaluation.paired import dominated_by, paired, return_sentence, verdict
from vicdata.plotting import plot_eval_histories, plot_eval_scatter
from vicdata.config import SimConfig
import json
from vicdata.data.lerobot_v3 import DatasetFiles
from vicdata.data.publish import staged_dataset
from dataclasses import asdict
from vicdata.data.provenance import dataset_key, register
from vicdata.data.schema import env_state_pipeline, episode_columns, sim_features
from vicdata.data.splits import make_splits
from vicdata.features.pipeline import FeaturePipeline
from vicdata.policies.teacher import HandcraftedTeacher

SHOWN = [("position_rmse_m", "pos. RMSE [mm]", 1000.0, "low"), ("attitude_rmse_deg", "att. RMSE [deg]", 1.0, "low"),
         ("high_friction_pitch_deg", f"|pitch| mu>={HIGH_FRICTION} [deg]", 1.0, "low"),
         ("contact_loss_s", "contact lost [s]", 1.0, "low"), ("contact_losses", "contact losses", 1.0, "low"),
         ("pitch_rate_rms_dps", "pitch rate RMS [deg/s]", 1.0, "low"),
         ("normal_force_mean_n", "F_n mean [N]", 1.0, "none"), ("normal_force_cv", "F_n CV", 1.0, "low"),
         ("out_of_contact_s", "gap > 1 mm [s]", 1.0, "low"), ("peak_pitch_rate_dps", "peak pitch rate [deg/s]", 1.0, "low"),
         ("gain_smoothness", "gain change [1/s]", 1.0, "low"), ("reward", "return", 1.0, "high")]


def _cell(x, scale):
    m, h = mean_ci(np.asarray(x) * scale)
    if not np.isfinite(m):
        return "–"
    return f"{m:.2f} ± {h:.2f}" if np.isfinite(h) else f"{m:.2f}"


def summary_markdown(table: pd.DataFrame, cfg) -> str:
    """The evaluation table per surface set, then generated statements: every comparison of a
    learned controller with the constants is a paired per-episode difference with its 95 %
    interval, and says "tied" where the interval holds zero."""
    lines = ["# Evaluation summary", "",
             f"{cfg.episodes} episodes per controller and surface set, seed {cfg.seed}; mean ± 95 % interval "
             "over episodes. Tracking metrics over the sliding phase; contact lost = time while sliding with "
             f"the true contact force <= {CONTACT_FLOOR_N} N; gap > 1 mm = geometric tip gap once contact is "
             "commanded. Comparisons below are paired (same wall, same episode seed): the mean per-episode "
             "difference ± its 95 % interval; \"tied\" where the interval holds zero.", ""]
    for fam, sub in table.groupby("surface_family", sort=False):
        lines += [f"## {fam}", "", "| controller | unstable | " + " | ".join(s[1] for s in SHOWN) + " |",
                  "|---|---|" + "---|" * len(SHOWN)]
        for pol, rows in sub.groupby("policy", sort=False):
            err = rows["error"].astype(str).str.len().gt(0).any()
            unstable = f"{int(rows['unstable'].sum())}/{len(rows)}" + (" (crashed)" if err else "")
            lines.append(f"| {pol} | {unstable} | " + " | ".join(_cell(rows[k], sc) for k, _, sc, _ in SHOWN) + " |")
        lines.append("")
        policies = list(dict.fromkeys(sub["policy"]))
        consts = [p for p in policies if p.startswith("const")]
        learned = [p for p in policies if not p.startswith("const")]
        for who in learned if consts else []:
            by = dominated_by(sub, who, TRACKING, consts)
            lines.append(f"- *{who}*: {return_sentence(sub, who, consts)}; dominated in "
                         f"(position RMSE, attitude RMSE, contact lost) by "
                         f"{', '.join(by) if by else 'no constant controller'}.")
            for key, name, scale, better in SHOWN:
                if better == "none" or key == "reward":
                    continue
                diffs = {c: paired(sub, who, c, key).scaled(scale) for c in consts}   # in the column's units
                wins = [c for c, d in diffs.items() if verdict(d, better == "high") == "worse"]
                if wins:
                    lines.append(f"  - {name}: significantly better than *{who}*: " + ", ".join(
                        f"{c} ({who} − {c}: {diffs[c].text()})" for c in wins) + ".")
        lines.append("")
    errors = table[table["error"].astype(str).str.len() > 0]
    if len(errors):
        lines += ["## Crashes", ""] + [f"- {r.policy} on {r.surface} (episode {r.episode}): {r.error}"
                                      for r in errors.drop_duplicates("policy").itertuples()]
    return "\n".join(lines) + "\n"


def write_report(table: pd.DataFrame, results: list[dict], jobs, cfg, out: Path) -> None:

    (out / "summary.md").write_text(summary_markdown(table, cfg))
    plot_eval_scatter(table, out / "scatter.png")
    first = jobs[0][1] if jobs else None
    histories = {}
    for (policy, surfaces, *_), r in zip(jobs, results):
        if surfaces == first and cfg.history_episode in r["steps"]:
            histories[table[table["policy_spec"] == policy]["policy"].iloc[0]] = r["steps"][cfg.history_episode]
    if histories:
        plot_eval_histories(histories, SimConfig.from_dict(cfg.sim), out / "histories.png",
                            title=f"episode {cfg.history_episode} on {Path(first).stem}")
    if cfg.rollouts:
        write_rollouts(table, results, jobs, cfg, out / "rollouts")


def write_rollouts(table, results, jobs, cfg, out: Path) -> None:
    """Every evaluation episode as a LeRobot v3.0 dataset in the sim schema; ``action`` is the
    evaluated controller's, ``teacher.action`` the teacher's label of the same states."""



    sim = SimConfig.from_dict(cfg.sim)
    pipe = FeaturePipeline.named("paper6", fps=sim.task.control_hz, vehicle=sim.vehicle)
    env_pipe = env_state_pipeline(pipe.spec["contact"], sim.task.control_hz)
    teacher = HandcraftedTeacher()
    with staged_dataset(out) as final:
        files = DatasetFiles(final, sim_features(pipe.names), fps=sim.task.control_hz)
        index = []
        key = dataset_key({"evaluation": asdict(cfg)})
        for (policy, surfaces, *_), r in zip(jobs, results):
            for e, steps in r["steps"].items():
                obs = {k: v for k, v in steps.items()}
                cols = episode_columns(steps, pipe.transform(obs), env_pipe.transform(obs), (key, len(index)))
                cols["teacher.action"] = teacher.act(obs)
                row = table[(table["policy_spec"] == policy) & (table["surface_family"] == Path(surfaces).stem if
                             Path(surfaces).suffix else table["surface_family"] == surfaces) & (table["episode"] == e)]
                name = row["policy"].iloc[0]
                files.add_episode(cols, task=f"{name} on {row['surface'].iloc[0]}")
                index.append({"index": len(index), "policy": name, "surface": row["surface"].iloc[0], "episode": e})
        files.finish()
        prov = {"format": "vicdata dataset 1", "source": "evaluation", "key": str(key), "episodes": index,
                "pipeline": pipe.to_dict(), "splits": make_splits(len(index), 0), "complete": True}
        (final / "meta" / "vicdata.json").write_text(json.dumps(prov, indent=1))
        register(key, prov)
