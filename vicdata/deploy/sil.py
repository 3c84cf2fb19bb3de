"""Software in the loop: an export flown in the simulator's closed loop against its Python student.

The same walls and episode seeds are flown three ways: the Python student (the simulator's own
safety layer on its command), its ONNX export under onnxruntime and its C export compiled and
called through ctypes (each with the export's own safety layer; :mod:`vicdata.policies.exported`).
Per episode the export must match the student: the return, position and attitude RMSE and the
contact lost within 1 % (the contact lost within one control period where 1 % of it is less),
the applied gains within 1e-4 (relative, physical units) over the first 2 s, and no divergence
after (every tick within 1 %).
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pandas as pd

from vicdata.config import SimConfig
from vicdata.evaluation.run import EvalConfig, evaluate_job
from vicdata.policies.exported import ExportPolicy, read_export
from vicdata.policies.factory import parse_policy, resolve_export
from vicdata.surfaces import load_surfaces

COMPARED = ("reward", "position_rmse_m", "attitude_rmse_deg", "contact_loss_s")
"""The per-episode metrics an export must reproduce."""
METRIC_TOLERANCE = 0.01
GAIN_TOLERANCE = 1e-4
EARLY_S = 2.0
DIVERGED = 0.01
"""A tick whose applied gain differs from the student's by more than this (relative) has diverged."""


def _physical(gains: np.ndarray, doc: dict) -> np.ndarray:
    lo = np.array([g["range"][0] for g in doc["outputs"]["gains"]])
    hi = np.array([g["range"][1] for g in doc["outputs"]["gains"]])
    return lo + np.asarray(gains) * (hi - lo)


def compare(model: str, export: str | Path, surfaces: str, episodes: int, seed: int = 0,
            engines: tuple[str, ...] = ("onnx", "c"), sim: dict | None = None) -> pd.DataFrame:
    """One row per engine and episode: the compared metrics of the export and of the student, their
    relative differences, the gains' largest relative difference in the first 2 s and after, and
    whether every tolerance holds (``ok``)."""
    export = resolve_export(str(export))
    doc = read_export(export)
    cfg = EvalConfig(policies=(model,), surfaces=(surfaces,), episodes=episodes, seed=seed, sim=sim or {})
    cfg_dict = dataclasses.asdict(cfg)
    walls = load_surfaces(surfaces)
    dt = SimConfig.from_dict(cfg.sim).task.control_dt
    reference = evaluate_job(model, parse_policy(model), surfaces, walls, cfg_dict, 1)
    rows = []
    for engine in engines:
        flown = evaluate_job(f"{engine}:{export}", ExportPolicy(engine, export), surfaces, walls, cfg_dict, 1)
        for ref, got in zip(reference["rows"], flown["rows"]):
            e = ref["episode"]
            g_ref = _physical(reference["steps"][e]["gains"], doc)
            g_got = _physical(flown["steps"][e]["gains"], doc)
            n = min(len(g_ref), len(g_got))
            rel = np.abs(g_got[:n] - g_ref[:n]) / np.abs(g_ref[:n])
            early = int(round(EARLY_S / dt))
            row = {"engine": engine, "surface": ref["surface"], "episode": e, "seed": ref["seed"],
                   "gain_rel_first_2s": float(rel[:early].max()), "gain_rel_after": float(rel[early:].max(initial=0.0)),
                   "same_length": len(g_ref) == len(g_got)}
            ok = row["gain_rel_first_2s"] <= GAIN_TOLERANCE and row["gain_rel_after"] <= DIVERGED and row["same_length"]
            for m in COMPARED:
                a, b = float(got[m]), float(ref[m])
                floor = dt if m == "contact_loss_s" else 0.0
                row[m], row[f"{m}_student"] = a, b
                row[f"{m}_rel"] = abs(a - b) / abs(b) if b else (0.0 if a == b else float("inf"))
                ok &= abs(a - b) <= max(METRIC_TOLERANCE * abs(b), floor)
            row["ok"] = bool(ok)
            rows.append(row)
    return pd.DataFrame(rows)


def summary(table: pd.DataFrame) -> pd.DataFrame:
    """Per engine and suite: episodes, episodes within every tolerance, the largest differences."""
    return table.groupby(["engine", "suite"] if "suite" in table else ["engine"]).agg(
        episodes=("ok", "size"), within=("ok", "sum"),
        gain_rel_first_2s=("gain_rel_first_2s", "max"), gain_rel_after=("gain_rel_after", "max"),
        **{f"{m}_rel": (f"{m}_rel", "max") for m in COMPARED}).reset_index()
