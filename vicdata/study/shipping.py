"""When a fine-tuned student ships.

A student fine-tuned by reinforcement learning from its behaviour-cloned parent (``BC + PPO``
from ``BC``) replaces the parent only when this rule says so. The rule was fixed before any
fine-tuned student was scored:

* the fine-tuning is run from **three** training seeds; each seed's checkpoint (the one kept on
  the validation suites) is compared with the parent on the held-out suites, episode by episode
  (same wall, same seed);
* each seed's return is **higher** than the parent's on at least **two** suites (the paired 95 %
  interval of the difference lies above zero) and **lower** on none; a suite whose interval holds
  zero is a tie, which is neither;
* each seed is **no worse in contact** on every suite: the upper end of the paired 95 % interval
  of ``contact_loss_s`` (seed − parent) lies below 1 % of the sliding time, 0.115 s of an 11.5 s
  slide.

A seed short, a suite lower or a suite's contact past the bound, and the parent stays. The
decision comes with one sentence that names, for each seed, the suites it is higher and lower
on and where its contact fails; ``vicdata study`` prints it in section (c) of ``STUDY.md`` and
shows the student that ships in (a) and (b).
"""
from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from vicdata.errors import VicdataError
from vicdata.evaluation.paired import paired
from vicdata.evaluation.selection import ContactMargin


@dataclass(frozen=True)
class FinetuneRule(ContactMargin):
    """When a fine-tuned student replaces its BC parent, fixed before any fine-tuning is scored:
    over ``seeds`` training seeds, each seed's checkpoint (chosen on the validation suites) is
    **higher** in return than the parent (paired 95 % interval above zero) on at least
    ``suites_higher`` held-out suites and **lower** on none, and **contact non-inferior** to the
    parent on every suite (upper end of the paired interval of ``contact_loss_s`` below
    ``contact_margin_share`` of the sliding time: 0.115 s of an 11.5 s slide)."""

    seeds: int = 3
    suites_higher: int = 2
    contact_margin_share: float = 0.01


def judge_finetune(table: pd.DataFrame, tuned: str, parent: str, rule: FinetuneRule = FinetuneRule(),
                   by: str = "policy") -> tuple[bool, pd.DataFrame]:
    """One seed: whether ``tuned`` passes against ``parent``, and one row per held-out suite (the
    paired return and contact differences and their verdicts)."""
    rows = []
    for family, sub in table.groupby("surface_family", sort=False):
        r, c = paired(sub, tuned, parent, "reward", by), paired(sub, tuned, parent, "contact_loss_s", by)
        if r.n == 0:
            raise VicdataError(f"fine-tuning rule on {family}: no paired episodes of {tuned!r} and {parent!r}")
        rows.append({"family": family, "tuned": tuned, "n": r.n, "return": r.mean, "return_half": r.half,
                     "verdict": "higher" if r.sign() > 0 else "lower" if r.sign() < 0 else "tied",
                     "contact_loss_s": c.mean, "contact_high_s": c.high, "contact_ok": bool(c.high < rule.margin_s)})
    out = pd.DataFrame(rows)
    ok = ((out["verdict"] == "higher").sum() >= rule.suites_higher and not (out["verdict"] == "lower").any()
          and bool(out["contact_ok"].all()))
    return ok, out


def finetune_ships(table: pd.DataFrame, seeds, parent: str, rule: FinetuneRule = FinetuneRule(),
                   by: str = "policy") -> tuple[bool, str]:
    """Whether the fine-tuned students ``seeds`` (one per training seed) replace ``parent``, and
    the sentence that says why."""
    verdicts = [(s, *judge_finetune(table, s, parent, rule, by)) for s in seeds]
    ships = len(verdicts) >= rule.seeds and all(ok for _, ok, _ in verdicts)
    return ships, _sentence(verdicts, parent, rule, ships)


def _sentence(verdicts, parent: str, rule: FinetuneRule, ships: bool) -> str:
    """The rule, each seed's suites and verdict, and the decision, in one sentence."""
    parts = []
    for s, ok, rows in verdicts:
        higher = ", ".join(rows.loc[rows.verdict == "higher", "family"]) or "no suite"
        lower = ", ".join(rows.loc[rows.verdict == "lower", "family"])
        contact = ", ".join(rows.loc[~rows.contact_ok, "family"])
        parts.append(f"{s}: higher on {higher}" + (f", lower on {lower}" if lower else "")
                     + (f", contact not within {rule.margin_s:.3f} s of {parent} on {contact}" if contact else "")
                     + (" (passes)" if ok else " (fails)"))
    head = (f"Fine-tuning rule (over {rule.seeds} training seeds, each higher than {parent} on ≥ "
            f"{rule.suites_higher} held-out suites, lower on none, contact within {rule.margin_s:.3f} s): ")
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
