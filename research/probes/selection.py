"""The student selection rule over the candidates on the validation suites, and the price of no
preview (the full teacher against the teacher without its look-ahead rules, and that one against
each candidate), all paired, from one evaluation table.

    vicdata eval --policies bc-force-all --policies research/candidates/bc-towers-all \\
        --policies research/candidates/bc-memory-all --policies research/candidates/bc-motion-all \\
        --policies teacher --policies teacher:reactive --policies grid \\
        --surfaces val-flat --surfaces val-step --surfaces val-rock --episodes 16 --seed 0 --workers 2 \\
        --no-rollouts --out VAL_DIR
    python research/probes/selection.py VAL_DIR/metrics.csv[,MORE_DIR/metrics.csv ...] [CANDIDATE ...]

Several tables (comma-separated) of the same suites, episodes and seed are joined
(:func:`vicdata.evaluation.paired.join_tables`): a candidate evaluated later pairs with the
references and constants of the first.

Prints Markdown tables: each candidate's verdict per family (contact against mid/mid and the
reactive teacher, the dominating constants, the paired return against mid/mid), the pick, and
the gap table.
"""
from __future__ import annotations

import sys

import pandas as pd

from vicdata.evaluation.paired import join_tables
from vicdata.evaluation.selection import SelectionRule, gap_markdown, preview_gap, select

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


def main(paths: str, candidates=CANDIDATES) -> None:
    table = join_tables(paths.split(","))
    rule = SelectionRule()
    pick, verdicts = select(table, list(candidates), rule)
    print(verdict_table(verdicts, rule))
    print(f"\nPick: {pick or 'none (no candidate passes on every family)'}\n")
    print(gap_markdown(preview_gap(table, list(candidates))))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:] or CANDIDATES)
