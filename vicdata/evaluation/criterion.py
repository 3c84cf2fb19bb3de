"""The study's verdict on a controller, per surface family, in the paper's own terms.

Each family is judged by its headline metrics (all lower is better), never by return:

* flat walls: ``high_friction_pitch_deg`` (the tilt on the high-friction patch);
* steps: ``pitch_rate_rms_dps`` (the pitch-rate oscillation at and after a step);
* rock: ``position_rmse_m`` and ``attitude_rmse_deg`` (the paper's two tracking axes).

A constant-gain pair is **feasible** on a family when none of its episodes went unstable and its
mean ``contact_loss_s`` is at most the contact margin (2 % of the slide: 0.23 s of an 11.5 s
slide): a constant that lets the tool leave the wall does not do the task.

A controller **passes** a family when

1. none of its episodes went unstable, its mean contact loss is within the margin, and the upper
   end of the paired 95 % interval of its contact loss − the nominal constant's (mid k_l / mid k_a)
   is below the margin;
2. on each headline metric the paired upper bound of (controller − nominal) is below 0: better
   than the paper's nominal baseline;
3. on each headline metric the paired upper bound of (controller − the best feasible constant on
   that metric) is at most 10 % of that constant's mean: non-inferior to the best fixed tuning
   that keeps the tool on the wall (on rock, "lower left of every constant" with a margin).

Across families it passes when, besides, no single constant is non-inferior to it (feasible, and
paired upper bound of constant − controller at most 10 % of the controller's mean, on every
headline metric) on every family.

Intervals pair episodes of the same wall and seed. When a suite flies a wall more than once, the
episodes are averaged per wall first and the intervals are over walls (the table says so:
``clustered``). Return is reported beside the verdict, with and without the action-change term
(0 for every constant); it gates nothing.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from vicdata.config import TaskConfig
from vicdata.errors import VicdataError
from vicdata.evaluation.paired import Paired, paired

MID_MID = "const mid k_l / mid k_a"
"""The paper's nominal constant-gain pair (mid k_l / mid k_a), as ``vicdata eval`` labels it."""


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


HEADLINE: dict[str, tuple[str, ...]] = {
    "flat": ("high_friction_pitch_deg",),
    "step": ("pitch_rate_rms_dps",),
    "rock": ("position_rmse_m", "attitude_rmse_deg"),
}
"""The headline metrics of each kind of surface family (all lower is better)."""


@dataclass(frozen=True)
class Criterion(ContactMargin):
    """The margins of the verdict, fixed before any held-out run."""

    non_inferiority: float = 0.10
    """Non-inferiority margin on a headline metric, as a share of the reference's mean."""
    nominal: str = MID_MID
    """The paper's nominal constant-gain baseline."""


def family_kind(family: str) -> str | None:
    """The kind (``flat``, ``step``, ``rock``) of a surface family named ``SUITE-KIND``
    (``heldout-flat``, ``val-rock``), or None for a family without headline metrics."""
    kind = str(family).rsplit("-", 1)[-1]
    return kind if kind in HEADLINE else None


def per_wall(sub: pd.DataFrame) -> tuple[pd.DataFrame, bool]:
    """The rows of one family with the episodes of a wall averaged when a wall flew more than
    once per controller (pairing then goes by wall), and whether that was done."""
    if not sub.groupby(["policy", "surface"]).size().gt(1).any():
        return sub, False
    numeric = [c for c in sub.columns if c not in ("policy", "surface_family", "surface", "episode", "seed")
               and pd.api.types.is_numeric_dtype(sub[c])]
    walls = sub.groupby(["policy", "surface_family", "surface"], sort=False)[numeric].mean().reset_index()
    return walls, True


def constants(sub: pd.DataFrame) -> list[str]:
    return sorted(p for p in set(sub["policy"]) if str(p).startswith("const"))


def _mean(sub: pd.DataFrame, who: str, metric: str) -> float:
    values = sub.loc[sub["policy"] == who, metric].to_numpy(dtype=float)
    values = values[np.isfinite(values)]
    return float(values.mean()) if len(values) else float("nan")


def feasible(sub: pd.DataFrame, who: str, crit: Criterion = Criterion()) -> bool:
    """No unstable episode and a mean contact loss within the margin."""
    rows = sub[sub["policy"] == who]
    return bool(len(rows)) and not rows["unstable"].astype(bool).any() and \
        _mean(sub, who, "contact_loss_s") <= crit.margin_s


def best_feasible(sub: pd.DataFrame, metric: str, crit: Criterion = Criterion()) -> str | None:
    """The feasible constant of one family's rows with the lowest mean ``metric`` (None when no
    constant keeps the tool on the wall)."""
    ok = [c for c in constants(sub) if feasible(sub, c, crit)]
    return min(ok, key=lambda c: _mean(sub, c, metric)) if ok else None


def _return(sub: pd.DataFrame, who: str, ref: str) -> tuple[Paired, Paired]:
    """Paired return of ``who`` − ``ref``, and the same without the action-change term."""
    total = paired(sub, who, ref, "reward")
    if "reward_action" not in sub.columns:
        return total, Paired(float("nan"), float("nan"), 0)
    without = sub.assign(reward_without_action=sub["reward"] - sub["reward_action"])
    return total, paired(without, who, ref, "reward_without_action")


def judge_family(sub: pd.DataFrame, controller: str, crit: Criterion = Criterion()) -> dict:
    """The verdict on one family's rows (one evaluation table, every controller on the same
    walls): a dict with the numbers behind each clause, ``passes`` and ``reason``."""
    family = str(sub["surface_family"].iloc[0])
    kind = family_kind(family)
    if kind is None:
        raise VicdataError(f"criterion: surface family {family!r} has no headline metrics (its name should end "
                           f"in one of {sorted(HEADLINE)})")
    missing = [p for p in (controller, crit.nominal) if p not in set(sub["policy"])]
    if missing:
        raise VicdataError(f"criterion on {family}: no episodes of {missing} in the table "
                           f"(has {sorted(set(sub['policy']))})")
    sub, clustered = per_wall(sub)
    consts = constants(sub)
    ok = [c for c in consts if feasible(sub, c, crit)]
    reasons = []
    loss = _mean(sub, controller, "contact_loss_s")
    vs_nominal = paired(sub, controller, crit.nominal, "contact_loss_s")
    unstable = bool(sub.loc[sub["policy"] == controller, "unstable"].astype(bool).any())
    row = {"family": family, "kind": kind, "controller": controller, "n": vs_nominal.n, "clustered": clustered,
           "unstable": unstable, "contact_loss_s": loss, "contact_vs_nominal_high_s": vs_nominal.high,
           "feasible_constants": ", ".join(ok)}
    if unstable:
        reasons.append("an episode went unstable")
    if not loss <= crit.margin_s:
        reasons.append(f"contact lost {loss:.3f} s on average (margin {crit.margin_s:.3f} s)")
    if not vs_nominal.high < crit.margin_s:
        reasons.append(f"contact loss vs {crit.nominal} {vs_nominal.mean:+.3f} ± {vs_nominal.half:.3f} s "
                       f"(margin {crit.margin_s:.3f} s)")
    slack = np.inf
    for metric in HEADLINE[kind]:
        d_nom = paired(sub, controller, crit.nominal, metric)
        row.update({f"{metric}": _mean(sub, controller, metric), f"{metric}_vs_nominal": d_nom.mean,
                    f"{metric}_vs_nominal_high": d_nom.high})
        if not d_nom.high < 0:
            reasons.append(f"{metric} vs {crit.nominal} {d_nom.mean:+.3g} ± {d_nom.half:.2g} (not below 0)")
        best = best_feasible(sub, metric, crit)
        row[f"{metric}_best_constant"] = best or ""
        if best is None:
            row.update({f"{metric}_vs_best": np.nan, f"{metric}_vs_best_high": np.nan, f"{metric}_margin": np.nan})
            continue
        margin = crit.non_inferiority * _mean(sub, best, metric)
        d_best = paired(sub, controller, best, metric)
        row.update({f"{metric}_vs_best": d_best.mean, f"{metric}_vs_best_high": d_best.high,
                    f"{metric}_margin": margin})
        if not d_best.high <= margin:
            reasons.append(f"{metric} vs {best} {d_best.mean:+.3g} ± {d_best.half:.2g} (margin {margin:.3g})")
        slack = min(slack, (margin - d_best.high) / margin if margin > 0 else -np.inf)
    ret, ret_without = _return(sub, controller, crit.nominal)
    row.update({"slack": slack if np.isfinite(slack) or slack == -np.inf else np.nan,
                "return_vs_nominal": ret.mean, "return_vs_nominal_half": ret.half,
                "return_without_action_vs_nominal": ret_without.mean,
                "return_without_action_vs_nominal_half": ret_without.half,
                "passes": not reasons, "reason": "; ".join(reasons)})
    return row


def non_inferior_constants(table: pd.DataFrame, controller: str, crit: Criterion = Criterion()) -> list[str]:
    """The constants that are feasible and non-inferior to ``controller`` (paired upper bound of
    constant − controller at most the margin, a share of the controller's mean) on every headline
    metric of every family of ``table``: a controller is worth adapting only if this is empty."""
    found = None
    for family, sub in table.groupby("surface_family", sort=False):
        kind = family_kind(str(family))
        if kind is None:
            continue
        sub, _ = per_wall(sub)
        here = set()
        for c in constants(sub):
            if not feasible(sub, c, crit):
                continue
            if all(paired(sub, c, controller, m).high <= crit.non_inferiority * _mean(sub, controller, m)
                   for m in HEADLINE[kind]):
                here.add(c)
        found = here if found is None else found & here
    return sorted(found or ())


def criterion(table: pd.DataFrame, controllers, crit: Criterion = Criterion()) -> pd.DataFrame:
    """The verdict on every controller of ``controllers`` on every family of ``table`` with
    headline metrics: one row per (controller, family), plus each controller's cross-family
    clause (``constants_non_inferior_everywhere``) and overall verdict (``passes_all``)."""
    judged = [f for f in dict.fromkeys(table["surface_family"]) if family_kind(str(f)) is not None]
    if not judged:
        raise VicdataError(f"criterion: no surface family with headline metrics in the table "
                           f"(has {sorted(set(table['surface_family']))})")
    controllers = list(controllers)
    if not controllers:
        raise VicdataError("criterion: no controller to judge")
    rows = []
    for controller in controllers:
        everywhere = non_inferior_constants(table, controller, crit)
        for family in judged:
            row = judge_family(table[table["surface_family"] == family], controller, crit)
            row["constants_non_inferior_everywhere"] = ", ".join(everywhere)
            rows.append(row)
    out = pd.DataFrame(rows)
    summary = out.groupby("controller", sort=False).agg(all_families=("passes", "all"),
                                                        cross=("constants_non_inferior_everywhere", "first"))
    out["passes_all"] = out["controller"].map(summary["all_families"] & (summary["cross"] == ""))
    return out


def pick(verdicts: pd.DataFrame) -> str:
    """The candidate that passes the most families; ties go to the largest worst-family slack
    (min over families and headline metrics of (margin − upper bound) / margin). Always one."""
    if verdicts.empty:
        raise VicdataError("criterion: no candidate to pick from")
    score = verdicts.groupby("controller", sort=False).agg(passed=("passes", "sum"), slack=("slack", "min"))
    score = score.assign(slack=score["slack"].fillna(-np.inf))
    best = score.sort_values(["passed", "slack"], ascending=False, kind="stable")
    return str(best.index[0])


def markdown(verdicts: pd.DataFrame) -> str:
    """The verdicts as a Markdown table: a row per controller, a cell per family."""
    families = list(dict.fromkeys(verdicts["family"]))
    lines = ["| controller | " + " | ".join(families) + " | no constant as good everywhere |",
             "|---|" + "---|" * (len(families) + 1)]
    for controller, rows in verdicts.groupby("controller", sort=False):
        cells = {}
        for _, r in rows.iterrows():
            cells[r["family"]] = "**pass**" if r["passes"] else f"fail: {r['reason']}"
        cross = rows["constants_non_inferior_everywhere"].iloc[0]
        lines.append(f"| {controller} | " + " | ".join(cells[f] for f in families) +
                     f" | {'yes' if not cross else 'no: ' + cross} |")
    if verdicts["clustered"].any():
        lines.append("\nWalls flown more than once are averaged per wall first; intervals are over walls.")
    return "\n".join(lines)


def return_markdown(verdicts: pd.DataFrame) -> str:
    """Return beside the verdicts (it gates nothing): paired return − the nominal constant per
    controller and family (mean ± 95 % half-width), and the same without the action-change term
    where the table has it."""
    families = list(dict.fromkeys(verdicts["family"]))
    without = verdicts["return_without_action_vs_nominal"].notna().any()
    head = "return − mid/mid" + (" / without r_action" if without else "")
    lines = ["| controller | " + " | ".join(f"{f}: {head}" for f in families) + " |",
             "|---|" + "---|" * len(families)]
    for controller, rows in verdicts.groupby("controller", sort=False):
        cells = {}
        for _, r in rows.iterrows():
            cell = f"{r['return_vs_nominal']:+.1f} ± {r['return_vs_nominal_half']:.1f}"
            if without:
                cell += (f" / {r['return_without_action_vs_nominal']:+.1f} ± "
                         f"{r['return_without_action_vs_nominal_half']:.1f}")
            cells[r["family"]] = cell
        lines.append(f"| {controller} | " + " | ".join(cells[f] for f in families) + " |")
    return "\n".join(lines)
