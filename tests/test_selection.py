"""The student selection rule is the study's criterion: the pick passes the most families, then
has the largest worst-family slack, and there is always one. Checked on hand-built tables whose
answers are worked out by hand, and on the committed validation tables."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from vicdata.errors import VicdataError
from vicdata.evaluation.criterion import Criterion, markdown, return_markdown
from vicdata.evaluation.selection import MID_MID, REACTIVE, ContactMargin, select

EPISODES = 8
ROOT = Path(__file__).resolve().parents[1]
A, B = "const low k_l / low k_a", "const high k_l / high k_a"
NOMINAL = [2.0, 2.2, 1.8, 2.0]
TIE = [1.0, 1.05, 0.95, 1.0]                     # against [1, 1, 1, 1]: differences 0, +0.05, -0.05, 0
SHARP = [0.9, 0.95, 0.85, 0.9]                   # 0.1 below TIE on every wall
HALF = stats.t.ppf(0.975, 3) * np.sqrt(0.005 / 3) / 2      # 95 % half-width of those differences: 0.065


def rows_of(name: str, metric: str, values: dict, contact: dict | None = None) -> list[dict]:
    """One family's rows: ``values[policy]`` per wall (4 walls, each flown twice with its own seed,
    as the validation suites do), contact loss 0 unless ``contact`` says otherwise; the return is
    -10 - value and the action-change term -0.5 per episode for a non-constant."""
    rows = []
    for policy, per_wall in values.items():
        for w, v in enumerate(per_wall):
            for r in range(2):
                e = 2 * w + r
                rows.append({"policy": policy, "surface_family": name, "surface": f"{name}-{w}", "episode": e,
                             "seed": 100 + e, metric: v, "contact_loss_s": (contact or {}).get(policy, 0.0),
                             "unstable": False, "reward": -10.0 - v,
                             "reward_action": 0.0 if policy.startswith("const") else -0.5})
    return rows


def table(flat: dict, step: dict, contact: dict | None = None) -> pd.DataFrame:
    """Flat walls on which the constant A is the best and steps on which B is: no constant is
    good on both. ``flat`` / ``step`` map each candidate to its per-wall headline metric."""
    return pd.DataFrame(
        rows_of("val-flat", "high_friction_pitch_deg", {**flat, MID_MID: NOMINAL, A: [1.0] * 4, B: [3.0] * 4}, contact)
        + rows_of("val-step", "pitch_rate_rms_dps", {**step, MID_MID: NOMINAL, A: [3.0] * 4, B: [1.0] * 4}, contact))


def test_the_margins_are_two_percent_of_the_slide_and_ten_percent_of_the_best_constant():
    assert ContactMargin().margin_s == pytest.approx(0.23) and Criterion().margin_s == pytest.approx(0.23)
    assert Criterion().non_inferiority == 0.10 and Criterion().nominal == MID_MID


def test_the_pick_passes_the_most_families_whatever_its_return_or_its_best_slack():
    """steady ties A on flat walls and B on steps (upper bound 0.065 against a margin of 0.1:
    slack 0.35 on both) and passes both; sharp is 0.1 ahead of A on flat walls (slack 1.35) but
    0.5 behind B on steps (slack -4); greedy tracks best of all but loses 0.3 s of contact."""
    t = table(flat={"greedy": [0.5] * 4, "sharp": SHARP, "steady": TIE},
              step={"greedy": [0.5] * 4, "sharp": [1.5] * 4, "steady": TIE}, contact={"greedy": 0.3})
    pick, verdicts = select(t, ["greedy", "sharp", "steady"])
    assert pick == "steady"
    v = verdicts.set_index(["controller", "family"])
    assert list(verdicts["passes"]) == [False, False, True, False, True, True]
    assert v.loc[("steady", "val-flat"), "slack"] == pytest.approx((0.1 - HALF) / 0.1)
    assert v.loc[("steady", "val-step"), "slack"] == pytest.approx((0.1 - HALF) / 0.1)
    assert v.loc[("sharp", "val-flat"), "slack"] == pytest.approx((0.1 + 0.1 - HALF) / 0.1)
    assert v.loc[("sharp", "val-step"), "slack"] == pytest.approx(-4.0)
    assert v.loc[("sharp", "val-step"), "reason"] == f"pitch_rate_rms_dps vs {B} +0.5 ± 0 (margin 0.1)"
    assert v.loc[("greedy", "val-flat"), "reason"].startswith("contact lost 0.300 s on average (margin 0.230 s)")
    # no constant is as good on both families: steady passes overall
    assert v.loc["steady", "passes_all"].all() and (v.loc["steady", "constants_non_inferior_everywhere"] == "").all()
    # return is reported, with and without the action-change term, and decides nothing: greedy's is the highest
    assert v.loc[("greedy", "val-flat"), "return_vs_nominal"] == pytest.approx(1.5)
    assert v.loc[("steady", "val-flat"), "return_vs_nominal"] == pytest.approx(1.0)
    assert v.loc[("steady", "val-flat"), "return_without_action_vs_nominal"] == pytest.approx(1.5)


def test_among_candidates_that_pass_as_many_families_the_largest_worst_slack_wins():
    t = table(flat={"steady": TIE, "sharp": SHARP}, step={"steady": TIE, "sharp": SHARP})
    pick, verdicts = select(t, ["steady", "sharp"])
    assert verdicts["passes"].all() and pick == "sharp"                   # worst slack 1.35 against 0.35
    assert select(t, ["steady"])[0] == "steady"


def test_the_rule_always_picks_one_also_when_none_passes_every_family():
    """sharp passes flat walls only, greedy nothing: sharp is the pick, and its rows say it fails."""
    t = table(flat={"greedy": [0.5] * 4, "sharp": SHARP}, step={"greedy": [0.5] * 4, "sharp": [1.5] * 4},
              contact={"greedy": 0.3})
    pick, verdicts = select(t, ["greedy", "sharp"])
    assert pick == "sharp" and not verdicts["passes_all"].any()
    assert markdown(verdicts).splitlines()[3].startswith("| sharp | **pass** | fail: pitch_rate_rms_dps vs")


def test_walls_flown_twice_are_judged_over_walls_and_the_contact_margin_is_the_rules():
    """16 rows per controller and family (4 walls × 2 seeds) give intervals over 4 walls; a student
    0.2 s of contact behind a nominal that holds it passes at 2 % of the slide (0.23 s) and fails at 1 %."""
    t = table(flat={"x": SHARP}, step={"x": SHARP}, contact={"x": 0.2})
    pick, verdicts = select(t, ["x"])
    assert (verdicts["n"] == 4).all() and verdicts["clustered"].all() and verdicts["passes"].all()
    assert "averaged per wall first" in markdown(verdicts)
    _, strict = select(t, ["x"], Criterion(contact_margin_share=0.01))
    assert not strict["passes"].any()
    assert strict["reason"].str.startswith("contact lost 0.200 s on average (margin 0.115 s)").all()


def test_a_missing_nominal_or_no_candidate_is_one_line():
    t = table(flat={"x": TIE}, step={"x": TIE})
    with pytest.raises(VicdataError, match="no episodes of \\['const mid k_l / mid k_a'\\]"):
        select(t[t["policy"] != MID_MID], ["x"])
    with pytest.raises(VicdataError, match="no candidate given"):
        select(t, [])


def _probe():
    spec = importlib.util.spec_from_file_location("selection_probe", ROOT / "research" / "probes" / "selection.py")
    probe = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(probe)
    return probe


def test_the_committed_validation_finding_is_what_the_rule_says_of_its_tables():
    """research/selection-on-validation.md prints the criterion's verdicts on the two committed
    validation tables joined (every wall flown twice: intervals over the 8 walls), the pick, the
    references' verdicts and the preview gap of the first table."""
    from vicdata.evaluation.paired import join_tables
    from vicdata.evaluation.selection import gap_markdown, preview_gap

    probe = _probe()
    first = ROOT / "research" / "selection" / "metrics.csv"
    t = join_tables([first, ROOT / "research" / "selection" / "more" / "metrics.csv"])
    candidates = probe.candidates_of(t)
    assert len(candidates) == 10 and "teacher" not in candidates
    pick, verdicts = select(t, candidates)
    page = (ROOT / "research" / "selection-on-validation.md").read_text()
    assert pick == "bc-motion-all" and probe.pick_line(pick, verdicts) in page
    assert "**Pick: bc-motion-all** (passes 1 of 3 families" in page
    assert markdown(verdicts) in page and return_markdown(verdicts) in page
    assert markdown(select(t, list(probe.REFERENCES))[1]).split("\n\n")[0] in page
    assert (verdicts["n"] == 8).all() and verdicts["clustered"].all()
    # bc-motion-all passes val-flat and nothing else; no student passes steps or rock; no constant as good everywhere
    passed = verdicts[verdicts["passes"]]
    assert list(zip(passed["controller"], passed["family"])) == [("bc-motion-all", "val-flat")]
    assert (verdicts["constants_non_inferior_everywhere"] == "").all()
    assert (verdicts.loc[verdicts.family == "val-step", "pitch_rate_rms_dps_best_constant"] == A).all()
    # the first table's four students get the same verdicts alone as joined
    _, alone = select(pd.read_csv(first), list(probe.GAP_CANDIDATES))
    assert markdown(alone).split("\n\n")[0] in page
    gap = gap_markdown(preview_gap(pd.read_csv(first), list(probe.GAP_CANDIDATES)))
    assert all(row in page for row in gap.splitlines()[2:])


def test_the_preview_gap_is_paired_per_family_and_sums():
    """teacher − reactive and reactive − student add up to teacher − student, per family, with the
    walls' own effect cancelled by pairing; a missing controller is named."""
    from vicdata.evaluation.selection import gap_markdown, preview_gap

    wall = np.linspace(-50, 50, EPISODES)                 # cancelled by pairing
    rows = []
    for family, (t, r, s) in {"val-flat": ((0, 0.0), (0, 0.0), (-10, 0.0)),
                              "val-rock": ((0, 0.1), (-900, 1.7), (-300, 0.2))}.items():
        for name, (ret, lost) in (("teacher", t), (REACTIVE, r), ("student", s)):
            for e in range(EPISODES):
                rows.append({"policy": name, "surface_family": family, "surface": f"{family}-{e}", "episode": e,
                             "seed": e, "reward": ret + wall[e], "contact_loss_s": lost + 0.01 * (e % 2)})
    gap = preview_gap(pd.DataFrame(rows), ["student"]).set_index(["a", "b", "family"])
    assert gap.loc[("teacher", REACTIVE, "val-rock"), "return"] == pytest.approx(900.0)
    assert gap.loc[(REACTIVE, "student", "val-rock"), "contact_loss_s"] == pytest.approx(1.5)
    assert gap.loc[("teacher", "student", "val-flat"), "return"] == pytest.approx(10.0)
    assert gap["return_half"].max() == pytest.approx(0.0, abs=1e-9)
    assert (gap.loc[("teacher", "student"), "return"].to_numpy()
            == pytest.approx(gap.loc[("teacher", REACTIVE), "return"].to_numpy()
                             + gap.loc[(REACTIVE, "student"), "return"].to_numpy()))
    md = gap_markdown(preview_gap(pd.DataFrame(rows), ["student"]))
    assert "| teacher − teacher:reactive | +0.0 ± 0.0 / +0.000 ± 0.000 | +900.0 ± 0.0 / -1.600 ± 0.000 |" in md
    with pytest.raises(VicdataError, match="no paired episodes of 'teacher:reactive' and 'nobody'"):
        preview_gap(pd.DataFrame(rows), ["nobody"])


def test_tables_of_the_same_episodes_join_and_pair(tmp_path):
    """A candidate evaluated later joins the first evaluation's references: its episodes pair with
    theirs; a controller in both keeps the first table's rows; other families are dropped."""
    from vicdata.evaluation.paired import join_tables, paired

    first = table(flat={}, step={})
    first["policy_spec"] = first["policy"]
    later = table(flat={"late": SHARP}, step={"late": SHARP})
    later["policy_spec"] = later["policy"]
    later.loc[later.policy == MID_MID, "reward"] += 1000.0           # must not replace the first's
    later = pd.concat([later, later[later.surface_family == "val-step"].assign(surface_family="val-rock")])
    first.to_csv(tmp_path / "a.csv", index=False)
    later.to_csv(tmp_path / "b.csv", index=False)
    joined = join_tables([tmp_path / "a.csv", tmp_path / "b.csv"])
    assert set(joined.surface_family) == {"val-flat", "val-step"}
    assert len(joined[joined.policy == MID_MID]) == 2 * EPISODES                # two families, 8 rows each
    # the return is -10 - the metric: late − mid/mid is NOMINAL − SHARP, 1.1 on average, on both families
    assert paired(joined, "late", MID_MID, "reward").mean == pytest.approx(1.1)
    assert select(joined, ["late"])[1]["passes"].all()
