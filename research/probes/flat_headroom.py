"""How much return is there to win on flat walls over the best constant? Every controller's
paired return against a reference constant, and the **hindsight oracle**: on each episode the
best of the constants that flew it (chosen after the fact, per wall and seed: an upper bound for
any rule that holds one pair of gains per wall, optimistic by its selection), paired against the
reference.

    vicdata eval --policies constant:0,0.3 --policies constant:0,0.4 --policies constant:0,0.5 \\
        --policies constant:0,0.6 --policies constant:0,0.7 --policies constant:0.1,0.5 \\
        --policies teacher --surfaces val-flat --episodes 16 --seed 0 --workers 2 --no-rollouts --out DIR
    python research/probes/flat_headroom.py DIR/metrics.csv [MORE_METRICS_CSV ...]

Tables from several evaluations of the same suite, episodes and seed are joined (episode seeds
depend only on suite, episode and seed, so their episodes pair); a controller in more than one
keeps its first table's rows, and only the first table's surface families are kept. The reference is constant low k_l / mid k_a (``constant:0,0.5``).
"""
from __future__ import annotations

import sys

import pandas as pd

from vicdata.evaluation.paired import join_tables, mean_ci, paired

REFERENCE = "constant:0,0.5"
KEYS = ["surface_family", "surface", "episode", "seed"]


def headroom(table: pd.DataFrame, reference: str = REFERENCE) -> tuple[pd.DataFrame, dict]:
    """Per controller (policy spec): mean return and the paired difference to ``reference``;
    and the oracle's paired difference, with how often each constant was its pick."""
    rows = []
    for spec in dict.fromkeys(table["policy_spec"]):
        d = paired(table, spec, reference, "reward", by="policy_spec")
        rows.append({"controller": spec, "return": table.loc[table.policy_spec == spec, "reward"].mean(),
                     "minus_reference": d.mean, "half": d.half, "n": d.n})
    consts = table[table["policy_spec"].str.startswith("constant:")]
    wide = consts.pivot_table(index=KEYS, columns="policy_spec", values="reward")
    gain = (wide.max(axis=1) - wide[reference]).to_numpy(dtype=float)
    m, h = mean_ci(gain)
    return pd.DataFrame(rows), {"mean": m, "half": h, "n": len(gain), "constants": wide.shape[1],
                                "picks": wide.idxmax(axis=1).value_counts().to_dict()}


def main(paths) -> None:
    table = join_tables(paths)
    rows, oracle = headroom(table)
    print(f"| controller | return | − {REFERENCE}, paired |\n|---|---|---|")
    for _, r in rows.sort_values("return", ascending=False).iterrows():
        print(f"| {r.controller} | {r['return']:.1f} | {r.minus_reference:+.2f} ± {r.half:.2f} (n = {r.n}) |")
    print(f"\nHindsight oracle over {oracle['constants']} constants − {REFERENCE}: "
          f"{oracle['mean']:+.2f} ± {oracle['half']:.2f} (paired, n = {oracle['n']}); picks: "
          + ", ".join(f"{k} {v}" for k, v in oracle["picks"].items()))


if __name__ == "__main__":
    main(sys.argv[1:] or sys.exit(__doc__))
