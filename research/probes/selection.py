"""The selection rule (the study's criterion, :mod:`vicdata.evaluation.criterion`) over the
candidates on the validation suites, and the price of no preview, all paired, from one evaluation
table.

    vicdata eval --policies bc-force-all --policies research/candidates/bc-towers-all \\
        --policies research/candidates/bc-memory-all --policies research/candidates/bc-motion-all \\
        --policies teacher --policies teacher:reactive --policies grid \\
        --surfaces val-flat --surfaces val-step --surfaces val-rock --episodes 16 --seed 0 --workers 2 \\
        --no-rollouts --out VAL_DIR
    python research/probes/selection.py VAL_DIR/metrics.csv[,MORE_DIR/metrics.csv ...] [CANDIDATE ...]
    python research/probes/selection.py --gap VAL_DIR/metrics.csv [CANDIDATE ...]

Several tables (comma-separated) of the same suites, episodes and seed are joined
(:func:`vicdata.evaluation.paired.join_tables`): a candidate evaluated later pairs with the
references and constants of the first. The candidates default to every controller of the table
that is neither a constant nor a teacher.

Prints Markdown: the criterion's verdict per candidate and family, the paired return of each
against mid/mid (with and without the action-change term, when the table has ``reward_action``),
the pick, and the same verdict on the teacher and ``teacher:reactive`` (references, never
picked). With ``--gap``: the price of no preview (teacher − ``teacher:reactive`` − each
candidate) instead.
"""
from __future__ import annotations

import sys

import pandas as pd

from vicdata.evaluation.criterion import markdown, return_markdown
from vicdata.evaluation.paired import join_tables
from vicdata.evaluation.selection import REACTIVE, TEACHER, gap_markdown, preview_gap, select

REFERENCES = (TEACHER, REACTIVE)
GAP_CANDIDATES = ("bc-force-all", "bc-towers-all", "bc-memory-all", "bc-motion-all")
"""The students of the preview-gap table (the shipped student and the first three candidates)."""


def candidates_of(table: pd.DataFrame) -> list[str]:
    """Every controller of ``table`` that is neither a constant nor a reference, in table order."""
    return [p for p in dict.fromkeys(table["policy"]) if not str(p).startswith("const") and p not in REFERENCES]


def pick_line(pick: str, verdicts: pd.DataFrame) -> str:
    mine = verdicts[verdicts["controller"] == pick]
    if bool(mine["passes_all"].iloc[0]):
        return f"**Pick: {pick}** (passes every family)."
    return (f"**Pick: {pick}** (passes {int(mine['passes'].sum())} of {len(mine)} families; "
            f"no candidate passes every family).")


def main(argv: list[str]) -> None:
    gap = bool(argv) and argv[0] == "--gap"
    argv = argv[1:] if gap else argv
    table = join_tables(argv[0].split(","))
    candidates = argv[1:] or (list(GAP_CANDIDATES) if gap else candidates_of(table))
    if gap:
        print(gap_markdown(preview_gap(table, candidates)))
        return
    pick, verdicts = select(table, candidates)
    print(markdown(verdicts))
    print()
    print(return_markdown(verdicts))
    print()
    print(pick_line(pick, verdicts))
    refs = [r for r in REFERENCES if r in set(table["policy"])]
    if refs:
        print()
        print(markdown(select(table, refs)[1]).split("\n\n")[0])


if __name__ == "__main__":
    main(sys.argv[1:])
