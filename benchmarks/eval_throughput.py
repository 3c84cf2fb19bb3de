"""Evaluation throughput with 1 and 2 workers, measured in one run (issue 6).

The same evaluation (teacher + the 3 x 3 constant grid on ``heldout-flat``, 2 episodes each: 20
episodes of 15 s) runs with ``--workers 1`` and ``--workers 2``, interleaved, best of two rounds
each; both must give the same ``metrics.csv`` (checked). Reports, evaluated episodes per second
and the speed-up of 2 workers over 1.

Prints one JSON object as its last line.
"""
from __future__ import annotations

import json
import tempfile
import time
from pathlib import Path

import pandas as pd

from vicdata.evaluation.run import EvalConfig, evaluate

EPISODES = 2
POLICIES = ("teacher", "grid")


def timed(workers: int, out: Path) -> tuple[float, pd.DataFrame]:
    cfg = EvalConfig(policies=POLICIES, surfaces=("heldout-flat",), episodes=EPISODES, seed=0, workers=workers)
    t0 = time.perf_counter()
    table = evaluate(cfg, out, progress=False)
    return time.perf_counter() - t0, table


def main() -> None:
    best = {1: float("inf"), 2: float("inf")}
    tables = {}
    with tempfile.TemporaryDirectory() as tmp:
        for rnd in range(2):
            for w in (1, 2):
                dt, table = timed(w, Path(tmp) / f"w{w}-{rnd}")
                best[w] = min(best[w], dt)
                tables[w] = table
                print(f"round {rnd} workers {w}: {dt:.1f} s")
    cols = ["policy", "surface", "episode", "reward", "position_rmse_m", "attitude_rmse_deg"]
    pd.testing.assert_frame_equal(tables[1][cols], tables[2][cols])
    n = len(tables[1])
    rate = {w: n / best[w] for w in best}
    result = {"episodes": n, "episodes_per_s": {"workers_1": round(rate[1], 3), "workers_2": round(rate[2], 3)},
              "workers_speedup": round(rate[2] / rate[1], 3), "target_speedup": 1.6, "same_metrics": True}
    print(f"evaluation: {rate[1]:.2f} episodes/s with 1 worker, {rate[2]:.2f} with 2 "
          f"(speed-up {rate[2] / rate[1]:.2f}, target >= 1.6)")
    print(json.dumps(result))


if __name__ == "__main__":
    main()
