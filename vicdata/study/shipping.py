"""When a fine-tuned student ships.

A student fine-tuned by reinforcement learning from its behaviour-cloned parent (``BC + PPO``
from ``BC``) replaces the parent only when this rule says so. The rule is stated in the study's
own terms, never in return, and was fixed before any fine-tuned student was scored:

* the fine-tuning is run from **three** training seeds; each seed's checkpoint (the one kept on
  the validation suites) is compared with the parent on the held-out suites, episode by episode
  (same wall, same seed);
* each seed **passes the study's criterion** on every held-out family
  (:func:`vicdata.evaluation.criterion.criterion`, the cross-family clause included);
* each seed is **non-inferior to the parent** on every headline metric of every family: the upper
  end of the paired 95 % interval of (seed − parent) is at most 10 % of the parent's mean;
* each seed is **better than the parent** on at least **two** families: on every headline metric
  of such a family the upper end of that interval is below zero (on rock: lower left on both
  tracking axes);
* each seed **keeps contact as the parent does**: the upper end of the paired interval of
  ``contact_loss_s`` (seed − parent) lies below 1 % of the sliding time (0.115 s of an 11.5 s
  slide) on every family.

A seed short, or one clause missed by one seed, and the parent stays. Return is reported beside the
decision and judges nothing. The decision comes with one sentence that names, for each seed, the
families it fails the criterion on, where it is better than the parent, where it is not
non-inferior and where its contact fails; ``vicdata study`` prints it in section (c) of
``STUDY.md`` and shows the student that ships in (a) and (b).
"""
from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from vicdata.errors import VicdataError
from vicdata.evaluation.criterion import HEADLINE, Criterion, criterion, family_kind
from vicdata.evaluation.paired import paired


@dataclass(frozen=True)
class FinetuneRule(Criterion):
    """When a fine-tuned student replaces its BC parent (fixed before any fine-tuning is scored):
    over ``seeds`` training seeds, each seed passes the criterion (the margins of
    :class:`~vicdata.evaluation.criterion.Criterion`) on every family, is non-inferior to the parent
    on every headline metric (``non_inferiority`` of the parent's mean), better on at least
    ``families_better`` families, and within ``parent_contact_share`` of the slide of the parent's
    contact loss on every family."""

    seeds: int = 3
    families_better: int = 2
    parent_contact_share: float = 0.01
    """The contact margin against the parent, as a share of the sliding time."""

    @property
    def parent_margin_s(self) -> float:
        return self.parent_contact_share * self.sliding_s


def judge_finetune(table: pd.DataFrame, tuned: str, parent: str, rule: FinetuneRule = FinetuneRule(),
                   by: str = "policy") -> tuple[bool, pd.DataFrame]:
    """One seed: whether ``tuned`` passes against ``parent``, and one row per family with headline
    metrics (its criterion verdict, the paired headline differences to the parent, whether it is
    non-inferior and better there, its contact difference, and the return beside them)."""
    t = table.assign(policy=table[by])
    verdicts = criterion(t, [tuned], rule)
    rows = []
    for family, sub in t.groupby("surface_family", sort=False):
        kind = family_kind(str(family))
        if kind is None:
            continue
        mine = verdicts[verdicts["family"] == family].iloc[0]
        c = paired(sub, tuned, parent, "contact_loss_s")
        if c.n == 0:
            raise VicdataError(f"fine-tuning rule on {family}: no paired episodes of {tuned!r} and {parent!r}")
        worse, better = [], True
        for metric in HEADLINE[kind]:
            d = paired(sub, tuned, parent, metric)
            if not d.high <= rule.non_inferiority * sub.loc[sub["policy"] == parent, metric].mean():
                worse.append(f"{metric} {d.mean:+.3g} ± {d.half:.2g}")
            better = better and d.high < 0
        r = paired(sub, tuned, parent, "reward")
        rows.append({"family": family, "tuned": tuned, "n": c.n, "criterion": bool(mine["passes"]),
                     "criterion_reason": mine["reason"], "non_inferior": not worse, "not_non_inferior": "; ".join(worse),
                     "better": better, "contact_loss_s": c.mean, "contact_high_s": c.high,
                     "contact_ok": bool(c.high < rule.parent_margin_s), "return": r.mean, "return_half": r.half})
    out = pd.DataFrame(rows)
    ok = (bool(verdicts["passes_all"].iloc[0]) and bool(out["non_inferior"].all())
          and int(out["better"].sum()) >= rule.families_better and bool(out["contact_ok"].all()))
    return ok, out


def finetune_ships(table: pd.DataFrame, seeds, parent: str, rule: FinetuneRule = FinetuneRule(),
                   by: str = "policy") -> tuple[bool, str]:
    """Whether the fine-tuned students ``seeds`` (one per training seed) replace ``parent``, and
    the sentence that says why."""
    verdicts = [(s, *judge_finetune(table, s, parent, rule, by)) for s in seeds]
    ships = len(verdicts) >= rule.seeds and all(ok for _, ok, _ in verdicts)
    return ships, _sentence(verdicts, parent, rule, ships)


def _sentence(verdicts, parent: str, rule: FinetuneRule, ships: bool) -> str:
    """The rule, each seed's families and verdict, and the decision, in one sentence."""
    parts = []
    for s, ok, rows in verdicts:
        failing = ", ".join(rows.loc[~rows.criterion, "family"])
        better = ", ".join(rows.loc[rows.better, "family"]) or "no family"
        worse = ", ".join(f"{f} ({w})" for f, w in zip(rows.family, rows.not_non_inferior) if w)
        contact = ", ".join(rows.loc[~rows.contact_ok, "family"])
        parts.append(f"{s}: " + (f"fails the criterion on {failing}; " if failing else "passes the criterion; ")
                     + f"better than {parent} on {better}"
                     + (f"; not non-inferior on {worse}" if worse else "")
                     + (f"; contact not within {rule.parent_margin_s:.3f} s of {parent} on {contact}" if contact else "")
                     + (" (passes)" if ok else " (fails)"))
    head = (f"Fine-tuning rule (over {rule.seeds} training seeds, each passing the criterion on every held-out "
            f"family, non-inferior to {parent} on every headline metric ({100 * rule.non_inferiority:.0f} %), "
            f"better on ≥ {rule.families_better} families, contact within {rule.parent_margin_s:.3f} s): ")
    tail = (f" → the fine-tuned student replaces {parent}." if ships else
            f" → not met{f' ({len(verdicts)} of the {rule.seeds} seeds it needs)' if len(verdicts) < rule.seeds else ''}: "
            f"{parent} stays.")
    return head + "; ".join(parts) + "." + tail


def shipping_decision(table: pd.DataFrame, tuned, parent: str, suites) -> tuple[bool, str]:
    """Whether ``tuned`` replaces ``parent`` by :class:`FinetuneRule`, judged on the suites
    ``suites`` of a study table (controllers in its ``controller`` column), and the sentence that
    says why; ``tuned`` is one controller or a list of them (one per training seed). A student
    without episodes does not ship."""
    seeds = [tuned] if isinstance(tuned, str) else list(tuned)
    if not all(s in set(table["controller"]) for s in seeds):
        return False, f"Fine-tuning rule: no episodes of {', '.join(seeds)} → {parent} stays."
    return finetune_ships(table[table["surface_family"].isin(list(suites))], seeds, parent, by="controller")


def shipping_verdict(table: pd.DataFrame, tuned, parent: str, suites) -> str:
    """:func:`shipping_decision`'s sentence."""
    return shipping_decision(table, tuned, parent, suites)[1]


def shipping_ok(table: pd.DataFrame, tuned, parent: str, suites) -> bool:
    """:func:`shipping_decision` as a yes / no."""
    return shipping_decision(table, tuned, parent, suites)[0]
