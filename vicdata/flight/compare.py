"""``vicdata compare``: sim vs flight, aligned at the contact impact as in the study.

Every episode of both datasets is aligned at its contact onset (the F/T normal force first
exceeding the threshold for at least 0.2 s); mean curves of pitch, gains and contact forces
are overlaid, and the table gives the RMSE between the mean curves per signal and the delay of
the flight's pitch response relative to the sim's (the lag maximising their cross-correlation).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from vicdata import outputs
from vicdata.config import SimConfig
from vicdata.control.impedance import physical_gains
from vicdata.data.load import load_dataset
from vicdata.data.publish import staged_dataset
from vicdata.features.contact import contact_frame_wrench, tool_params
from vicdata.flight.ingest import contact_runs
from vicdata.plotting import plot_comparison
from vicdata.errors import VicdataError

WINDOW = (-1.0, 8.0)
SIGNALS = {"pitch_deg": "pitch [deg]", "k_l": "k_l [N/m]", "k_a": "k_a [N m/rad]",
           "force_normal": "normal force [N]", "force_friction": "friction force [N]"}


def _episodes(dataset, threshold: float):
    """Per episode: contact-onset frame and the signals, for every episode with a contact."""
    ds = load_dataset(dataset, split="all")
    sim = SimConfig()
    tool = tool_params(sim.vehicle)
    if ds.provenance and ds.provenance.get("source") == "flight":
        t = ds.provenance["mapping"]["tool"]
        tool = {"tool_mass": t["tool_mass"], "tool_arm": t["tool_arm"]}
    out = []
    for e, sl in ds.episode_slices().items():
        quat = ds.numpy("observation.quaternion")[sl].astype(np.float64)
        cw = contact_frame_wrench(ds.numpy("observation.wrench")[sl].astype(np.float64), quat, **tool)
        runs = contact_runs(cw["normal"] > threshold, ds.fps)
        if not runs:
            continue
        gains = physical_gains(ds.numpy("observation.gains")[sl].astype(np.float64), sim.controller)
        out.append((runs[0][0], {"pitch_deg": np.rad2deg(ds.numpy("observation.attitude_rpy")[sl][:, 1]),
                                 "k_l": gains[:, 0], "k_a": gains[:, 1],
                                 "force_normal": cw["normal"], "force_friction": cw["friction"]}))
    return ds.fps, out


def aligned_curves(episodes, fps: int, window: tuple[float, float]):
    """Time since impact (K,) and per-episode curves (E, K) of each signal over ``window``."""
    lags = np.arange(int(round(window[0] * fps)), int(round(window[1] * fps)))
    curves = {k: np.array([sig[k][onset + lags] for onset, sig in episodes]) for k in SIGNALS}
    return lags / fps, curves


def delay_estimate(a: np.ndarray, b: np.ndarray, fps: float, max_lag_s: float = 0.5) -> float:
    """Lag of b behind a [s] maximising their (mean-removed) cross-correlation."""
    a, b = a - a.mean(), b - b.mean()
    m = int(max_lag_s * fps)
    best, lag = -np.inf, 0
    for k in range(-m, m + 1):
        x, y = (a[:len(a) - k], b[k:]) if k >= 0 else (a[-k:], b[:len(b) + k])
        c = float(np.dot(x, y) / max(len(x), 1))
        if c > best:
            best, lag = c, k
    return lag / fps


def compare(sim_dir, flight_dir, out: str | Path, overwrite: bool = False) -> dict:
    """Overlay ``sim_dir``'s and ``flight_dir``'s episodes aligned at contact; write compare.csv,
    compare.md and compare.png to ``out`` (a comparison written there before is replaced only with
    ``overwrite``)."""
    outputs.claim(out, "comparison", overwrite, inputs=[sim_dir, flight_dir])
    out = Path(out)
    fps, sim_eps = _episodes(sim_dir, 0.5)
    fps2, fl_eps = _episodes(flight_dir, 0.5)
    if fps != fps2:
        raise VicdataError(f"fps differ: sim {fps}, flight {fps2}; featurize one to the other's rate")
    if not sim_eps or not fl_eps:
        raise VicdataError(f"no episode with a contact (sim: {len(sim_eps)}, flight: {len(fl_eps)})")
    # the window shrinks to what every episode has before and after its impact
    lengths = [len(sig["pitch_deg"]) for _, sig in sim_eps + fl_eps]
    pre = min(WINDOW[0] * -fps, min(o for o, _ in sim_eps + fl_eps)) / fps
    post = min(WINDOW[1] * fps, min(n - o for (o, _), n in zip(sim_eps + fl_eps, lengths))) / fps
    window = (-pre, post)
    t, sim = aligned_curves(sim_eps, fps, window)
    _, fl = aligned_curves(fl_eps, fps, window)
    rows = []
    for k, label in SIGNALS.items():
        a, b = sim[k].mean(0), fl[k].mean(0)
        rows.append({"signal": k, "unit": label.split("[")[-1].rstrip("]"),
                     "sim_mean": float(a.mean()), "flight_mean": float(b.mean()),
                     "rmse": float(np.sqrt(np.mean((a - b) ** 2))),
                     "delay_s": delay_estimate(a, b, fps) if k in ("pitch_deg", "force_normal") else np.nan})
    table = pd.DataFrame(rows)
    with staged_dataset(out, kind="comparison") as final:
        final.mkdir(parents=True)
        table.to_csv(final / "compare.csv", index=False)
        md = ["| signal | sim mean | flight mean | RMSE | delay [s] |", "|---|---|---|---|---|"]
        for r in rows:
            delay = "" if np.isnan(r["delay_s"]) else f"{r['delay_s']:+.2f}"
            md.append(f"| {r['signal']} [{r['unit']}] | {r['sim_mean']:.3f} | {r['flight_mean']:.3f} | "
                      f"{r['rmse']:.3f} | {delay} |")
        md.append(f"\nEpisodes aligned at contact onset: sim {len(sim['pitch_deg'])}, flight {len(fl['pitch_deg'])} "
                  f"(episodes without a contact are left out); window {window[0]:+.2f} to {window[1]:+.2f} s.")
        (final / "compare.md").write_text("\n".join(md) + "\n")
        plot_comparison(t, sim, fl, SIGNALS, final / "compare.png")
    return {"table": table, "paths": {"csv": out / "compare.csv", "md": out / "compare.md",
                                      "plot": out / "compare.png"}}
