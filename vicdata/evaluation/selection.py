"""The rule that picks a student among candidates, written down before any held-out run.

It reads one evaluation table (``metrics.csv`` of ``vicdata eval``) on the **validation** suites
in which every candidate, the references and the nine grid constants flew the same walls with
the same seeds, and judges each candidate on every surface family:

1. **contact non-inferior** to each reference (constant mid/mid and the teacher without preview,
   ``teacher:reactive``): the upper end of the paired 95 % interval of
   ``contact_loss_s`` (candidate − reference) lies below the margin, a fixed share of the
   sliding time (2 %: 0.23 s of an 11.5 s slide);
2. **dominated by no constant** in (position RMSE, attitude RMSE, contact lost), on paired
   intervals;
3. among the candidates that pass both on every family, the **highest paired return** against
   the first reference, summed over the families.

A candidate that fails is reported with the first reason; when none passes, nothing is picked.
The held-out suites then run once, for the pick.
"""
from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from vicdata.config import TaskConfig
from vicdata.errors import VicdataError
from vicdata.evaluation.metrics import TRACKING
from vicdata.evaluation.paired import dominated_by, paired

MID_MID = "const mid k_l / mid k_a"
REACTIVE = "teacher:reactive"


@dataclass(frozen=True)
class ContactMargin:
    """A non-inferiority margin on ``contact_loss_s``: a share of one episode's sliding time."""

    contact_margin_share: float = 0.02
    """The margin, as a share of the sliding time."""
    sliding_s: float = TaskConfig().duration_s - TaskConfig().slide_start_s
    """Sliding time of one episode [s] (the default episode's)."""

    @property
    def margin_s(self) -> float:
        return self.contact_margin_share * self.sliding_s


@dataclass(frozen=True)
class SelectionRule(ContactMargin):
    references: tuple[str, ...] = (MID_MID, REACTIVE)
    """Contact references; the first one is also the return reference."""


def judge(table: pd.DataFrame, candidate: str, rule: SelectionRule = SelectionRule()) -> pd.DataFrame:
    """One row per surface family: the paired contact differences against each reference (upper
    end of the interval), the dominating constants, the paired return against the first
    reference, and whether the family passes."""
    rows = []
    for family, sub in table.groupby("surface_family", sort=False):
        policies = set(sub["policy"])
        missing = [p for p in (candidate, *rule.references) if p not in policies]
        if missing:
            raise VicdataError(f"selection on {family}: no episodes of {missing} in the table "
                               f"(has {sorted(policies)})")
        consts = sorted(p for p in policies if p.startswith("const"))
        row = {"family": family, "candidate": candidate}
        reasons = []
        for ref in rule.references:
            d = paired(sub, candidate, ref, "contact_loss_s")
            row[f"contact_vs_{ref}_high_s"] = d.high
            if not d.high < rule.margin_s:
                reasons.append(f"contact not within {rule.margin_s:.3f} s of {ref} "
                               f"({d.mean:+.3f} ± {d.half:.3f} s)")
        by = dominated_by(sub, candidate, TRACKING, consts)
        row["dominated_by"] = ", ".join(by)
        if by:
            reasons.append(f"dominated by {', '.join(by)}")
        ret = paired(sub, candidate, rule.references[0], "reward")
        row.update(return_vs_ref=ret.mean, return_vs_ref_half=ret.half, passes=not reasons,
                   reason="; ".join(reasons))
        rows.append(row)
    return pd.DataFrame(rows)


def select(table: pd.DataFrame, candidates, rule: SelectionRule = SelectionRule()) -> tuple[str | None, pd.DataFrame]:
    """The pick (or None) and the verdict of every candidate on every family."""
    verdicts = pd.concat([judge(table, c, rule) for c in candidates], ignore_index=True)
    summary = verdicts.groupby("candidate", sort=False).agg(passes=("passes", "all"),
                                                            return_sum=("return_vs_ref", "sum"))
    eligible = summary[summary["passes"]]
    pick = None if eligible.empty else str(eligible["return_sum"].idxmax())
    return pick, verdicts


TEACHER = "teacher"


def preview_gap(table: pd.DataFrame, students, teacher: str = TEACHER, reactive: str = REACTIVE,
                by: str = "policy") -> pd.DataFrame:
    """The price of no preview, paired per surface family, in return and contact lost: the full
    teacher − the teacher without its look-ahead rules (what preview buys a teacher), then the
    reactive teacher − each student (what a student without preview still leaves), then the full
    teacher − each student (the sum). One row per (pair, family): mean and 95 % half-width of each."""
    pairs = [(teacher, reactive)] + [(reactive, s) for s in students] + [(teacher, s) for s in students]
    rows = []
    for family, sub in table.groupby("surface_family", sort=False):
        for a, b in pairs:
            r, c = paired(sub, a, b, "reward", by), paired(sub, a, b, "contact_loss_s", by)
            if r.n == 0:
                raise VicdataError(f"preview gap on {family}: no paired episodes of {a!r} and {b!r}")
            rows.append({"a": a, "b": b, "family": family, "n": r.n, "return": r.mean, "return_half": r.half,
                         "contact_loss_s": c.mean, "contact_loss_half_s": c.half})
    return pd.DataFrame(rows)


def gap_markdown(gap: pd.DataFrame) -> str:
    """:func:`preview_gap` as one Markdown table: a row per pair, a column per family."""
    families = list(dict.fromkeys(gap["family"]))
    lines = ["| pair (a − b), paired | " + " | ".join(f"{f}: return / contact lost [s]" for f in families) + " |",
             "|---|" + "---|" * len(families)]
    for (a, b), rows in gap.groupby(["a", "b"], sort=False):
        cells = {r.family: f"{r['return']:+.1f} ± {r.return_half:.1f} / {r.contact_loss_s:+.3f} ± "
                           f"{r.contact_loss_half_s:.3f}" for _, r in rows.iterrows()}
        lines.append(f"| {a} − {b} | " + " | ".join(cells[f] for f in families) + " |")
    return "\n".join(lines)

