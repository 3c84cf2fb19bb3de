"""Evaluation outputs: ``summary.md`` (the table a paper would print), ``scatter.png``,
``histories.png`` (one episode, every controller) and the rollouts as a dataset."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from vicdata.evaluation.metrics import HIGH_FRICTION, dominated_by, mean_ci

SHOWN = [("position_rmse_m", "pos. RMSE [mm]", 1000.0, "low"), ("attitude_rmse_deg", "att. RMSE [deg]", 1.0, "low"),
         ("high_friction_pitch_deg", f"|pitch| mu>={HIGH_FRICTION} [deg]", 1.0, "low"),
         ("out_of_contact_s", "out of contact [s]", 1.0, "low"), ("peak_pitch_rate_dps", "peak pitch rate [deg/s]", 1.0, "low"),
         ("gain_smoothness", "gain change [1/s]", 1.0, "low"), ("reward", "return", 1.0, "high")]


def _cell(x, scale):
    m, h = mean_ci(np.asarray(x) * scale)
    if not np.isfinite(m):
        return "–"
    return f"{m:.2f} ± {h:.2f}" if np.isfinite(h) else f"{m:.2f}"


def summary_markdown(table: pd.DataFrame, cfg) -> str:
    lines = ["# Evaluation summary", "",
             f"{cfg.episodes} episodes per controller and surface set, seed {cfg.seed}; mean ± 95 % interval "
             "over episodes. Tracking metrics over the sliding phase; out of contact = geometric tip gap > 1 mm.", ""]
    for fam, sub in table.groupby("surface_family", sort=False):
        lines += [f"## {fam}", "", "| controller | unstable | " + " | ".join(s[1] for s in SHOWN) + " |",
                  "|---|---|" + "---|" * len(SHOWN)]
        for pol, rows in sub.groupby("policy", sort=False):
            err = rows["error"].astype(str).str.len().gt(0).any()
            unstable = f"{int(rows['unstable'].sum())}/{len(rows)}" + (" (crashed)" if err else "")
            lines.append(f"| {pol} | {unstable} | " + " | ".join(_cell(rows[k], sc) for k, _, sc, _ in SHOWN) + " |")
        lines.append("")
        means = sub.groupby("policy", sort=False)[[k for k, *_ in SHOWN]].mean()
        learned = [p for p in means.index if not p.startswith("const")]
        for key, name, _, better in SHOWN:
            col = means[key].dropna()
            if col.empty:
                continue
            best = col.idxmax() if better == "high" else col.idxmin()
            if best.startswith("const") and learned:
                lines.append(f"- **{name}**: the constant controller *{best}* is best here "
                             f"({col[best]:.3g}), better than {', '.join(learned)}.")
        consts = [p for p in means.index if p.startswith("const")]
        for who in learned if consts else []:
            by = dominated_by(means, who, among=consts)
            higher = [c for c in consts if means.loc[c, "reward"] >= means.loc[who, "reward"]]
            lines.append(f"- *{who}*: dominated in (position RMSE, attitude RMSE, out of contact) by "
                         f"{', '.join(by) if by else 'no constant controller'}; "
                         f"{'constants with a return at least as high: ' + ', '.join(higher) if higher else 'a higher return than every constant'}.")
        lines.append("")
    errors = table[table["error"].astype(str).str.len() > 0]
    if len(errors):
        lines += ["## Crashes", ""] + [f"- {r.policy} on {r.surface} (episode {r.episode}): {r.error}"
                                      for r in errors.drop_duplicates("policy").itertuples()]
    return "\n".join(lines) + "\n"


def write_report(table: pd.DataFrame, results: list[dict], jobs, cfg, out: Path) -> None:
    from vicdata.plotting import plot_eval_histories, plot_eval_scatter

    (out / "summary.md").write_text(summary_markdown(table, cfg))
    plot_eval_scatter(table, out / "scatter.png")
    first = jobs[0][1] if jobs else None
    histories = {}
    for (policy, surfaces, *_), r in zip(jobs, results):
        if surfaces == first and cfg.history_episode in r["steps"]:
            histories[table[table["policy_spec"] == policy]["policy"].iloc[0]] = r["steps"][cfg.history_episode]
    if histories:
        from vicdata.config import SimConfig
        plot_eval_histories(histories, SimConfig.from_dict(cfg.sim), out / "histories.png",
                            title=f"episode {cfg.history_episode} on {Path(first).stem}")
    if cfg.rollouts:
        write_rollouts(table, results, jobs, cfg, out / "rollouts")


def write_rollouts(table, results, jobs, cfg, out: Path) -> None:
    """Every evaluation episode as a LeRobot v3.0 dataset in the sim schema; ``action`` is the
    evaluated controller's, ``teacher.action`` the teacher's label of the same states."""
    import json
    import shutil

    from vicdata.config import SimConfig
    from vicdata.data.lerobot_v3 import DatasetFiles
    from vicdata.data.publish import publish, staging_dir
    from vicdata.data.schema import episode_columns, sim_features
    from vicdata.data.splits import make_splits
    from vicdata.features.pipeline import FeaturePipeline
    from vicdata.policies.teacher import HandcraftedTeacher

    sim = SimConfig.from_dict(cfg.sim)
    pipe = FeaturePipeline.named("paper6", fps=sim.task.control_hz, vehicle=sim.vehicle)
    teacher = HandcraftedTeacher()
    staging = staging_dir(out)
    if staging.exists():
        shutil.rmtree(staging)
    files = DatasetFiles(staging / "dataset", sim_features(pipe.names), fps=sim.task.control_hz)
    index = []
    for (policy, surfaces, *_), r in zip(jobs, results):
        for e, steps in r["steps"].items():
            obs = {k: v for k, v in steps.items()}
            cols = episode_columns(steps, pipe.transform(obs))
            cols["teacher.action"] = teacher.act(obs)
            row = table[(table["policy_spec"] == policy) & (table["surface_family"] == Path(surfaces).stem if
                         Path(surfaces).suffix else table["surface_family"] == surfaces) & (table["episode"] == e)]
            name = row["policy"].iloc[0]
            files.add_episode(cols, task=f"{name} on {row['surface'].iloc[0]}")
            index.append({"policy": name, "surface": row["surface"].iloc[0], "episode": e})
    files.finish()
    (staging / "dataset" / "meta" / "vicdata.json").write_text(json.dumps(
        {"format": "vicdata dataset 1", "source": "evaluation", "episodes": index, "pipeline": pipe.to_dict(),
         "splits": make_splits(len(index), 0), "complete": True}, indent=1))
    publish(staging / "dataset", out)
    shutil.rmtree(staging, ignore_errors=True)
