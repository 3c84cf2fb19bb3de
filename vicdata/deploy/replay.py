"""``vicdata replay``: a policy open loop over a recorded dataset, its gains against the applied ones.

The check before a flight test: feed the recorded signals of every episode (sim or ingested
flight) through the policy tick by tick, state carried, and compare what it would command (after
the safety layer, physical units) with the gains that were applied in the recording.
A model directory runs as the Python student; an export directory under onnxruntime (its
``policy.onnx``) or, without one, as its compiled C.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from vicdata.deploy.export import load_student
from vicdata.deploy.onboard import from_student, pack_inputs, python_gains
from vicdata.policies.exported import CRunner, ExportError, OnnxRunner, read_export, run_episode
from vicdata import outputs
from vicdata.data.load import load_dataset, resolve
from vicdata.data.publish import staged_dataset
from vicdata.plotting import plt


def _runner(policy: str | Path):
    p = Path(policy)
    if (p / "policy.json").is_file():
        doc = read_export(p)
        runner = OnnxRunner(p) if (p / "policy.onnx").is_file() else CRunner(p)
        return doc, (lambda signals: run_episode(runner, pack_inputs(doc["inputs"], signals))), \
            ("onnxruntime" if isinstance(runner, OnnxRunner) else "C")
    student = load_student(policy)
    step = from_student(student)
    return step.document(), (lambda signals: python_gains(student, step, signals)), "python"


def replay(policy: str | Path, dataset: str | Path, out: str | Path, episodes: list[int] | None = None,
           overwrite: bool = False) -> dict:
    """Write ``replay.csv`` (per frame), ``replay.md`` (per episode) and ``replay.png`` to ``out``
    (a replay vicdata wrote there before is replaced only with ``overwrite``)."""
    outputs.claim(out, "replay", overwrite, inputs=[policy, dataset])

    doc, run, engine = _runner(policy)
    ds = load_dataset(resolve(dataset), "all")
    lacking = [i["signal"] for i in doc["inputs"] if f"observation.{i['signal']}" not in ds.features]
    if lacking:
        raise ExportError(f"{dataset}: lacks {['observation.' + s for s in lacking]}, which {doc['name']} reads")
    lo = np.array([g["range"][0] for g in doc["outputs"]["gains"]])
    hi = np.array([g["range"][1] for g in doc["outputs"]["gains"]])
    slices = ds.episode_slices()
    chosen = episodes if episodes is not None else list(range(len(slices)))
    bad = [e for e in chosen if not 0 <= e < len(slices)]
    if bad:
        raise ExportError(f"{dataset}: --episodes {bad}: the dataset has episodes 0..{len(slices) - 1}")
    cols = {i["signal"]: ds.numpy(f"observation.{i['signal']}") for i in doc["inputs"]}
    applied_all = ds.numpy("observation.gains") if "observation.gains" in ds.features else None
    frames, rows = [], []
    for e in chosen:
        sl = slices[e]
        gains = run({k: v[sl] for k, v in cols.items()})
        t = np.arange(len(gains)) / doc["fps"]
        frame = pd.DataFrame({"episode": e, "time": t, "k_l_policy": gains[:, 0], "k_a_policy": gains[:, 1]})
        row = {"episode": e, "frames": len(gains)}
        if applied_all is not None:
            applied = lo + applied_all[sl] * (hi - lo)
            frame["k_l_applied"], frame["k_a_applied"] = applied[:, 0], applied[:, 1]
            for j, g in enumerate(("k_l", "k_a")):
                row[f"{g}_mae"] = float(np.abs(gains[:, j] - applied[:, j]).mean())
                c = np.corrcoef(gains[:, j], applied[:, j])[0, 1] if gains[:, j].std() > 0 and applied[:, j].std() > 0 else np.nan
                row[f"{g}_corr"] = float(c)
        frames.append(frame)
        rows.append(row)
    out = Path(out)
    with staged_dataset(out, kind="replay") as final:
        final.mkdir(parents=True)
        _write(final, frames, rows, doc, engine, dataset, chosen)
    return {"summary": pd.DataFrame(rows), "engine": engine, "paths": [out / "replay.csv", out / "replay.md", out / "replay.png"]}


def _write(final: Path, frames: list, rows: list, doc: dict, engine: str, dataset, chosen) -> None:
    summary = pd.DataFrame(rows)
    table = pd.concat(frames, ignore_index=True)
    table.to_csv(final / "replay.csv", index=False)
    lines = [f"# Replay of {doc['name']} ({engine}) over {dataset}", "",
             f"{len(chosen)} episodes, open loop: the recorded signals in, the gains it would command after the "
             "safety layer (k_l N/m, k_a N m/rad) against the gains applied in the recording.", "",
             "| " + " | ".join(summary.columns) + " |", "|" + "---|" * len(summary.columns)]
    for r in rows:
        lines.append("| " + " | ".join(f"{v:.3f}" if isinstance(v, float) else str(v) for v in r.values()) + " |")
    (final / "replay.md").write_text("\n".join(lines) + "\n")
    _plot(table, final / "replay.png", doc["name"])


def _plot(table: pd.DataFrame, path: Path, name: str) -> None:

    eps = list(table.episode.unique())[:4]
    fig, ax = plt.subplots(2, len(eps), figsize=(4 * len(eps), 5), squeeze=False, sharex="col")
    for c, e in enumerate(eps):
        t = table[table.episode == e]
        for r, (g, unit) in enumerate((("k_l", "N/m"), ("k_a", "N m/rad"))):
            ax[r, c].plot(t.time, t[f"{g}_policy"], label=f"{name} (open loop)", lw=1.0)
            if f"{g}_applied" in t:
                ax[r, c].plot(t.time, t[f"{g}_applied"], label="applied (recorded)", lw=1.0, alpha=0.8)
            ax[r, c].set_ylabel(f"{g} [{unit}]")
            ax[r, c].grid(alpha=0.3)
        ax[0, c].set_title(f"episode {e}")
        ax[1, c].set_xlabel("time [s]")
    ax[0, 0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
