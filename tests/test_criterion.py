"""The study's criterion on tables whose answers are worked out by hand, and on the committed
held-out report."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from vicdata.evaluation.criterion import Criterion, criterion, judge_family, pick
from vicdata.evaluation.paired import paired
from vicdata.evaluation.selection import MID_MID

A, B = "const low k_l / low k_a", "const high k_l / high k_a"
REPORT = Path(__file__).resolve().parents[1] / "eval" / "report-bc-force-all" / "metrics.csv"


def table(family: str, metric: str, values: dict, contact: dict | None = None, repeats: int = 1) -> pd.DataFrame:
    """One family's rows: ``values[policy]`` per wall (4 walls, each flown ``repeats`` times with
    the same value), contact loss 0 unless ``contact[policy]`` says otherwise."""
    rows = []
    for policy, per_wall in values.items():
        for w, v in enumerate(per_wall):
            for r in range(repeats):
                e = w * repeats + r
                rows.append({"policy": policy, "surface_family": family, "surface": f"{family}-{w}", "episode": e,
                             "seed": 100 + e, metric: v, "contact_loss_s": (contact or {}).get(policy, 0.0),
                             "unstable": False, "reward": -10.0 - v})
    return pd.DataFrame(rows)


NOMINAL = [2.0, 2.2, 1.8, 2.0]
TIE = [1.0, 1.05, 0.95, 1.0]            # vs [1, 1, 1, 1]: differences 0, +0.05, -0.05, 0
T3 = stats.t.ppf(0.975, 3)
HALF = T3 * np.sqrt(0.005 / 3) / 2      # the 95 % half-width of those four differences: 0.065


def test_a_controller_within_the_margin_of_the_best_feasible_constant_passes():
    t = table("x-flat", "high_friction_pitch_deg", {"ctl": TIE, MID_MID: NOMINAL, A: [1.0] * 4, B: [3.0] * 4})
    row = judge_family(t, "ctl")
    assert row["passes"], row["reason"]
    assert row["high_friction_pitch_deg_best_constant"] == A
    assert row["high_friction_pitch_deg_vs_best_high"] == pytest.approx(HALF)
    assert row["high_friction_pitch_deg_margin"] == pytest.approx(0.1)          # 10 % of A's mean, 1.0
    assert row["high_friction_pitch_deg_vs_nominal"] == pytest.approx(-1.0)
    assert row["slack"] == pytest.approx((0.1 - HALF) / 0.1)
    assert not row["clustered"] and row["n"] == 4


def test_a_controller_beyond_the_margin_fails_naming_the_constant_and_the_numbers():
    late = [v + 0.1 for v in TIE]                                                 # +0.1 ± 0.065 > 0.1
    t = table("x-flat", "high_friction_pitch_deg", {"ctl": late, MID_MID: NOMINAL, A: [1.0] * 4})
    row = judge_family(t, "ctl")
    assert not row["passes"]
    assert row["reason"] == f"high_friction_pitch_deg vs {A} +0.1 ± {HALF:.2g} (margin 0.1)"


def test_a_controller_that_loses_contact_fails_though_it_tracks_best():
    t = table("x-flat", "high_friction_pitch_deg", {"ctl": TIE, MID_MID: NOMINAL, A: [1.0] * 4},
              contact={"ctl": 0.3})
    row = judge_family(t, "ctl")
    assert not row["passes"] and row["reason"].startswith("contact lost 0.300 s on average (margin 0.230 s)")
    assert "contact loss vs const mid k_l / mid k_a +0.300" in row["reason"]


def test_an_infeasible_constant_is_no_reference():
    """The same controller fails against a constant that keeps contact and passes when that
    constant loses it (the best feasible one is then the nominal pair)."""
    late = [v + 0.1 for v in TIE]
    values = {"ctl": late, MID_MID: NOMINAL, A: [1.0] * 4}
    assert not judge_family(table("x-flat", "high_friction_pitch_deg", values), "ctl")["passes"]
    row = judge_family(table("x-flat", "high_friction_pitch_deg", values, contact={A: 0.5}), "ctl")
    assert row["passes"], row["reason"]
    assert row["feasible_constants"] == MID_MID and row["high_friction_pitch_deg_best_constant"] == MID_MID


def test_walls_flown_twice_are_averaged_per_wall_first():
    values = {"ctl": TIE, MID_MID: NOMINAL, A: [1.0] * 4}
    once = judge_family(table("x-flat", "high_friction_pitch_deg", values), "ctl")
    twice = judge_family(table("x-flat", "high_friction_pitch_deg", values, repeats=2), "ctl")
    assert twice["clustered"] and twice["n"] == 4
    assert twice["high_friction_pitch_deg_vs_best_high"] == pytest.approx(once["high_friction_pitch_deg_vs_best_high"])
    # treated as 8 independent episodes the interval would be half as wide (2.36 * 0.0378 / sqrt 8)
    naive = stats.t.ppf(0.975, 7) * np.sqrt(0.01 / 7) / np.sqrt(8)
    raw = paired(table("x-flat", "high_friction_pitch_deg", values, repeats=2), "ctl", A, "high_friction_pitch_deg")
    assert raw.n == 8 and raw.high == pytest.approx(naive) and naive == pytest.approx(0.0316, abs=1e-4)
    assert HALF == pytest.approx(0.0650, abs=1e-4)


def test_cross_family_a_constant_as_good_everywhere_fails_the_controller():
    """``ctl`` ties A on flat walls and B on steps: it passes both families, and no constant is as
    good on both; a constant that ties it on both would make adapting pointless."""
    flat = table("x-flat", "high_friction_pitch_deg", {"ctl": TIE, MID_MID: NOMINAL, A: [1.0] * 4, B: [3.0] * 4})
    step = table("x-step", "pitch_rate_rms_dps", {"ctl": TIE, MID_MID: NOMINAL, A: [3.0] * 4, B: [1.0] * 4})
    v = criterion(pd.concat([flat, step]), ["ctl"])
    assert v["passes"].all() and v["passes_all"].all() and (v["constants_non_inferior_everywhere"] == "").all()
    step_a = table("x-step", "pitch_rate_rms_dps", {"ctl": TIE, MID_MID: NOMINAL, A: [1.0] * 4, B: [3.0] * 4})
    v = criterion(pd.concat([flat, step_a]), ["ctl"])
    assert v["passes"].all() and not v["passes_all"].any()
    assert (v["constants_non_inferior_everywhere"] == A).all()


def test_the_pick_passes_most_families_then_has_the_largest_worst_slack():
    flat = table("x-flat", "high_friction_pitch_deg",
                 {"near": TIE, "far": [0.9, 0.95, 0.85, 0.9], "bad": [1.5] * 4, MID_MID: NOMINAL, A: [1.0] * 4})
    v = criterion(flat, ["bad", "near", "far"])
    assert list(v["passes"]) == [False, True, True]
    assert pick(v) == "far"                                     # both pass; far is 0.1 ahead of A
    assert pick(v[v["controller"] == "bad"]) == "bad"           # the rule always picks one


def test_the_committed_held_out_report_gives_its_verdicts():
    """The teacher passes every held-out family; the shipped student passes steps, misses flat
    walls on tilt against low k_l / mid k_a and rock on position against mid k_l / low k_a."""
    v = criterion(pd.read_csv(REPORT), ["teacher", "bc-force-all"]).set_index(["controller", "family"])
    assert v.loc["teacher", "passes"].all()
    student = v.loc["bc-force-all"]
    assert student.loc["heldout-step", "passes"]
    flat, rock = student.loc["heldout-flat"], student.loc["heldout-rock"]
    assert not flat["passes"] and flat["high_friction_pitch_deg_best_constant"] == "const low k_l / mid k_a"
    assert flat["high_friction_pitch_deg_vs_best"] == pytest.approx(0.43, abs=0.01)
    assert flat["high_friction_pitch_deg_margin"] == pytest.approx(0.16, abs=0.005)
    assert not rock["passes"] and rock["position_rmse_m_best_constant"] == "const mid k_l / low k_a"
    assert rock["position_rmse_m_vs_best"] == pytest.approx(0.00044, abs=2e-5)
    assert rock["position_rmse_m_margin"] == pytest.approx(0.0015, abs=5e-5)
    assert "attitude_rmse_deg" not in rock["reason"]


def test_a_family_without_headline_metrics_or_a_missing_nominal_is_one_line():
    from vicdata.errors import VicdataError

    t = table("eval-3patch", "high_friction_pitch_deg", {"ctl": TIE, MID_MID: NOMINAL})
    with pytest.raises(VicdataError, match="no surface family with headline metrics"):
        criterion(t, ["ctl"])
    with pytest.raises(VicdataError, match="no episodes of"):
        judge_family(table("x-flat", "high_friction_pitch_deg", {"ctl": TIE}), "ctl", Criterion())
