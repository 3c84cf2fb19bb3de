"""The rule that picks a student among candidates on the validation suites: the study's criterion.

It reads one evaluation table (``metrics.csv`` of ``vicdata eval``, or several joined with
:func:`vicdata.evaluation.paired.join_tables`) on the **validation** suites, in which every
candidate and the nine grid constants (the nominal mid k_l / mid k_a among them) flew the same
walls with the same seeds, and judges each candidate on every surface family by
:func:`vicdata.evaluation.criterion.criterion`: headline metrics per family, paired against the
nominal constant and against the best feasible constant with a 10 % margin, contact within 2 % of
the slide, and no constant as good on every family. The pick is
:func:`vicdata.evaluation.criterion.pick`: the candidate that passes the most families, ties going
to the largest worst-family slack. The rule always picks one candidate, also when none passes
every family: the verdicts say how far the pick is from the bar. The held-out suites then run
once, for the pick.
"""
from __future__ import annotations

import pandas as pd

from vicdata.errors import VicdataError
from vicdata.evaluation.criterion import MID_MID, ContactMargin, Criterion, criterion, family_kind, pick
from vicdata.evaluation.paired import paired
from vicdata.evaluation.run import label
from vicdata.learn.ppo import episode_rows
from vicdata.policies.factory import expand_policies, parse_policy

__all__ = ["MID_MID", "REACTIVE", "TEACHER", "ContactMargin", "Criterion", "CriterionJudge", "gap_markdown",
           "preview_gap", "select"]

REACTIVE = "teacher:reactive"


def select(table: pd.DataFrame, candidates, crit: Criterion = Criterion()) -> tuple[str, pd.DataFrame]:
    """The pick and the verdict of every candidate on every family of ``table`` with headline
    metrics (:func:`vicdata.evaluation.criterion.criterion`: one row per candidate and family, with
    ``passes``, ``reason``, ``slack`` and ``passes_all``). There is always a pick; whether it
    passes is in its rows."""
    candidates = list(candidates)
    if not candidates:
        raise VicdataError("selection: no candidate given")
    verdicts = criterion(table, candidates, crit)
    return pick(verdicts), verdicts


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



class CriterionJudge:
    """Keep-best by the study's criterion for ``vicdata finetune``: the nine grid constants fly the
    fine-tuning's fixed selection episodes once; each checkpoint's episodes are then judged against
    them (:func:`vicdata.evaluation.criterion.criterion`) and scored by the families it passes and
    its worst-family slack, as the selection rule scores a candidate. Built by
    :meth:`factory` (the ``judge_factory`` of :func:`vicdata.learn.finetune.finetune`)."""

    def __init__(self, surfaces, families, seeds, sim, crit: Criterion = Criterion()):
        kinds = {f: family_kind(f) for f in families}
        if not any(kinds.values()):
            raise VicdataError(f"keep-best by the criterion: none of the selection suites {sorted(set(families))} is a "
                               "surface family with headline metrics (a name ending in flat, step or rock); choose "
                               "such suites with --select-surfaces")
        self.crit = crit
        rows = []
        for spec in expand_policies(["grid"]):
            rows += episode_rows(parse_policy(spec), label(spec), surfaces, families, seeds, sim)
        self.constants = pd.DataFrame(rows)

    @classmethod
    def factory(cls, crit: Criterion = Criterion()):
        """``judge_factory`` for :func:`vicdata.learn.finetune.finetune`."""
        return lambda surfaces, families, seeds, sim: cls(surfaces, families, seeds, sim, crit)

    def __call__(self, rows: list[dict]) -> dict:
        table = pd.concat([self.constants, pd.DataFrame(rows)], ignore_index=True)
        table = table[table["surface_family"].map(lambda f: family_kind(str(f)) is not None)]
        who = str(rows[0]["policy"])
        verdicts = criterion(table, [who], self.crit)
        failing = verdicts[~verdicts["passes"]]
        return {"passed": int(verdicts["passes"].sum()), "slack": float(verdicts["slack"].min()),
                "verdict": "; ".join(f"{r.family}: {r.reason}" for r in failing.itertuples()) or "passes every family"}
