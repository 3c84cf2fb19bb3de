"""The student selection rule over the candidates on the validation suites, and the price of no
preview (the full teacher against the teacher without its look-ahead rules, and that one against
each candidate), all paired, from one evaluation table.

    vicdata eval --policies bc-force-all --policies research/candidates/bc-towers-all \\
        --policies research/candidates/bc-memory-all --policies research/candidates/bc-motion-all \\
        --policies teacher --policies teacher:reactive --policies grid \\
        --surfaces val-flat --surfaces val-step --surfaces val-rock --episodes 16 --seed 0 --workers 2 \\
        --no-rollouts --out VAL_DIR
    python research/probes/selection.py VAL_DIR/metrics.csv [CANDIDATE ...]

Prints Markdown tables: each candidate's verdict per family (contact against mid/mid and the
reactive teacher, the dominating constants, the paired return against mid/mid), the pick, and
the gap table.
"""
from __future__ import annotations

import sys

import pandas as pd

from vicdata.evaluation.paired import paired
from vicdata.evaluation.selection import REACTIVE, SelectionRule, select

CANDIDATES = ("bc-force-all", "bc-towers-all", "bc-memory-all", "bc-motion-all")


def verdict_table(verdicts: pd.DataFrame, rule: SelectionRule) -> str:
    lines = [f"| candidate | family | contact − mid/mid, upper 95 % [s] | contact − reactive, upper 95 % [s] "
             f"| dominated by | return − mid/mid | passes |", "|---|---|---|---|---|---|---|"]
    mid, reactive = (f"contact_vs_{ref}_high_s" for ref in rule.references)
    for _, r in verdicts.iterrows():
        lines.append(f"| {r['candidate']} | {r['family']} | {r[mid]:+.3f} | {r[reactive]:+.3f} "
                     f"| {r['dominated_by'] or '–'} | {r['return_vs_ref']:+.1f} ± {r['return_vs_ref_half']:.1f} "
                     f"| {'yes' if r['passes'] else 'no'} |")
    lines.append(f"\nMargin: {rule.margin_s:.3f} s ({rule.contact_margin_share:.0%} of a {rule.sliding_s:g} s slide).")
    return "\n".join(lines)


def gap_table(table: pd.DataFrame, candidates) -> str:
    """Paired return and contact lost: teacher − reactive teacher, reactive teacher − each candidate."""
    pairs = [("teacher", REACTIVE)] + [(REACTIVE, c) for c in candidates]
    families = list(dict.fromkeys(table["surface_family"]))
    lines = ["| pair (a − b) | " + " | ".join(f"{f}: return / contact lost [s]" for f in families) + " |",
             "|---|" + "---|" * len(families)]
    for a, b in pairs:
        cells = []
        for f in families:
            sub = table[table["surface_family"] == f]
            r, c = paired(sub, a, b, "reward"), paired(sub, a, b, "contact_loss_s")
            cells.append(f"{r.mean:+.1f} ± {r.half:.1f} / {c.mean:+.3f} ± {c.half:.3f}")
        lines.append(f"| {a} − {b} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(path: str, candidates=CANDIDATES) -> None:
    table = pd.read_csv(path)
    rule = SelectionRule()
    pick, verdicts = select(table, list(candidates), rule)
    print(verdict_table(verdicts, rule))
    print(f"\nPick: {pick or 'none (no candidate passes on every family)'}\n")
    print(gap_table(table, candidates))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:] or CANDIDATES)
