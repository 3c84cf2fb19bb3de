"""Closed-loop parity of a student's exports: the ONNX and the C export flown in the simulator
against the Python student, on the same walls and seeds (vicdata.deploy.sil).

Per engine and held-out suite (16 walls, one episode each): the episodes within every tolerance
(return, position and attitude RMSE, contact lost within 1 %; gains within 1e-4 relative over
the first 2 s and within 1 % after), and the largest differences.

    python benchmarks/sil_parity.py [--model bc-force-all] [--episodes 16]
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("HF_HUB_OFFLINE", "1")

import pandas as pd  # noqa: E402

from vicdata.deploy.sil import compare, summary  # noqa: E402

SUITES = ("heldout-flat", "heldout-step", "heldout-rock")


def main(model: str, episodes: int) -> pd.DataFrame:
    t0 = time.perf_counter()
    table = pd.concat([compare(model, model, s, episodes).assign(suite=s) for s in SUITES], ignore_index=True)
    out = summary(table)
    with pd.option_context("display.width", 200, "display.max_columns", 20):
        print(out.to_string(index=False, float_format=lambda v: f"{v:.2e}"))
    print(f"{len(table)} episodes in {time.perf_counter() - t0:.0f} s; all within tolerance: {bool(table['ok'].all())}")
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default="bc-force-all", help="a shipped model's name or a model directory with export/")
    ap.add_argument("--episodes", type=int, default=16)
    a = ap.parse_args()
    main(a.model, a.episodes)
