"""Evaluation throughput with 1 and 2 workers, measured in one run.

The same evaluation (teacher + the 3 x 3 constant grid on ``heldout-flat``, 2 episodes each: 20
episodes of 15 s) runs with ``--workers 1`` and ``--workers 2``, interleaved, best of two rounds
each; every run must write the same ``metrics.csv``, byte for byte (checked: ``same_metrics``,
and the script fails if not). Reports, evaluated episodes per second and the speed-up of 2
workers over 1.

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


def timed(workers: int, out: Path, episodes: int, policies) -> tuple[float, pd.DataFrame]:
    cfg = EvalConfig(policies=tuple(policies), surfaces=("heldout-flat",), episodes=episodes, seed=0, workers=workers)
    t0 = time.perf_counter()
    table = evaluate(cfg, out, progress=False)
    return time.perf_counter() - t0, table


def different_lines(a: bytes, b: bytes) -> list[str]:
    """The first lines where two CSV files differ (for the error message)."""
    la, lb = a.decode().splitlines(), b.decode().splitlines()
    out = [f"line {i + 1}: {x!r} vs {y!r}" for i, (x, y) in enumerate(zip(la, lb)) if x != y][:3]
    return out + ([f"{len(la)} vs {len(lb)} lines"] if len(la) != len(lb) else [])


def main(episodes: int = EPISODES, policies=POLICIES) -> dict:
    best = {1: float("inf"), 2: float("inf")}
    csvs = {}
    with tempfile.TemporaryDirectory() as tmp:
        for rnd in range(2):
            for w in (1, 2):
                out = Path(tmp) / f"w{w}-{rnd}"
                dt, table = timed(w, out, episodes, policies)
                best[w] = min(best[w], dt)
                csvs[f"workers {w}, round {rnd}"] = (out / "metrics.csv").read_bytes()
                print(f"round {rnd} workers {w}: {dt:.1f} s")
    (first, ref), *others = csvs.items()
    diffs = {name: different_lines(ref, data) for name, data in others if data != ref}
    n = len(table)
    rate = {w: n / best[w] for w in best}
    result = {"episodes": n, "episodes_per_s": {"workers_1": round(rate[1], 3), "workers_2": round(rate[2], 3)},
              "workers_speedup": round(rate[2] / rate[1], 3), "target_speedup": 1.6, "same_metrics": not diffs}
    print(f"evaluation: {rate[1]:.2f} episodes/s with 1 worker, {rate[2]:.2f} with 2 "
          f"(speed-up {rate[2] / rate[1]:.2f}, target >= 1.6); metrics.csv of all {len(csvs)} runs "
          + ("identical" if not diffs else f"DIFFER from {first}'s: {diffs}"))
    print(json.dumps(result))
    if diffs:
        raise SystemExit(1)
    return result


if __name__ == "__main__":
    main()
