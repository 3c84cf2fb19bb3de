"""The student selection rule: contact non-inferior to mid/mid and to the teacher without preview
(margin: 2 % of the slide), dominated by no constant, then the highest paired return summed over
the families. Checked on tables whose answers are known by construction."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from vicdata.errors import VicdataError
from vicdata.evaluation.selection import MID_MID, REACTIVE, SelectionRule, judge, select

EPISODES = 8


def table(candidates: dict) -> pd.DataFrame:
    """Two families, the references and two constants; ``candidates`` maps a name to per-family
    offsets (return, contact lost [s], position RMSE [m]) from mid/mid, the same on every episode
    but for a small wobble (so intervals are narrow and finite)."""
    wobble = np.linspace(-1, 1, EPISODES)
    base = {MID_MID: (0.0, 0.10, 0.010), REACTIVE: (40.0, 0.30, 0.008),
            "const low k_l / mid k_a": (10.0, 0.12, 0.009), "const high k_l / high k_a": (-200.0, 0.05, 0.020)}
    rows = []
    for family in ("val-flat", "val-rock"):
        for name, off in {**base, **{k: v[family] for k, v in candidates.items()}}.items():
            ret, lost, pos = off if name not in candidates else (off[0], 0.10 + off[1], 0.010 + off[2])
            for e in range(EPISODES):
                rows.append({"policy": name, "surface_family": family, "surface": f"{family}-{e}", "episode": e,
                             "seed": e, "reward": -100.0 + ret + wobble[e], "contact_loss_s": lost + 0.001 * wobble[e],
                             "position_rmse_m": pos + 1e-5 * wobble[e], "attitude_rmse_deg": 2.0 + 0.01 * wobble[e]})
    return pd.DataFrame(rows)


def test_the_margin_is_two_percent_of_the_slide():
    assert SelectionRule().margin_s == pytest.approx(0.23)


def test_the_rule_picks_the_best_return_among_those_that_hold_contact_and_are_not_dominated():
    t = table({
        # the best return, but 0.3 s more contact lost than mid/mid on rock: out
        "greedy": {"val-flat": (60.0, 0.0, 0.0), "val-rock": (90.0, 0.30, 0.0)},
        # holds contact, but a constant is better in tracking and no worse in anything: out
        "dominated": {"val-flat": (30.0, 0.02, 0.003), "val-rock": (30.0, 0.0, 0.0)},
        # eligible, summed paired return 20 + 25 = 45
        "steady": {"val-flat": (20.0, 0.0, -0.002), "val-rock": (25.0, 0.1, -0.002)},
        # eligible, summed 40 + 0 = 40
        "flat-only": {"val-flat": (40.0, 0.0, -0.002), "val-rock": (0.0, 0.0, -0.002)},
    })
    pick, verdicts = select(t, ["greedy", "dominated", "steady", "flat-only"])
    assert pick == "steady"
    why = verdicts.set_index(["candidate", "family"])["reason"]
    assert why["greedy", "val-rock"].startswith(f"contact not within 0.230 s of {MID_MID} (+0.300")
    assert why["greedy", "val-flat"] == ""
    assert "dominated by const low k_l / mid k_a" in why["dominated", "val-flat"]
    steady = verdicts[verdicts["candidate"] == "steady"]
    np.testing.assert_allclose(steady["return_vs_ref"].sum(), 45.0, atol=1e-9)


def test_contact_within_the_margin_of_the_reactive_teacher_but_not_of_mid_mid_fails():
    t = table({"x": {"val-flat": (50.0, 0.2, -0.002), "val-rock": (50.0, 0.2, -0.002)}})
    # 0.2 s more than mid/mid (a constant difference: its interval is a point) and as much as the reactive
    # teacher: inside the 0.23 s margin of both
    pick, _ = select(t, ["x"])
    assert pick == "x"
    strict = SelectionRule(contact_margin_share=0.01)            # 0.115 s
    pick, verdicts = select(t, ["x"], strict)
    assert pick is None and (~verdicts["passes"]).all()


def test_nothing_is_picked_when_no_candidate_passes_and_a_missing_reference_is_an_error():
    t = table({"bad": {"val-flat": (5.0, 0.5, 0.0), "val-rock": (5.0, 0.5, 0.0)}})
    assert select(t, ["bad"])[0] is None
    with pytest.raises(VicdataError, match="no episodes of \\['teacher:reactive'\\]"):
        judge(t[t["policy"] != REACTIVE], "bad")


def test_the_committed_validation_finding_is_what_the_rule_says_of_its_table():
    """research/selection-on-validation.md prints the rule's verdicts on the committed table."""
    import importlib.util
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    spec = importlib.util.spec_from_file_location("selection_probe", root / "research" / "probes" / "selection.py")
    probe = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(probe)
    t = pd.read_csv(root / "research" / "selection" / "metrics.csv")
    pick, verdicts = select(t, list(probe.CANDIDATES))
    page = (root / "research" / "selection-on-validation.md").read_text()
    assert pick is None and "**Pick: none.**" in page
    assert probe.verdict_table(verdicts, SelectionRule()).split("\n\n")[0] in page
    from vicdata.evaluation.selection import gap_markdown, preview_gap
    assert all(row in page for row in gap_markdown(preview_gap(t, list(probe.CANDIDATES))).splitlines()[2:])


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

    first = table({})
    first["policy_spec"] = first["policy"]
    later = table({"late": {"val-flat": (7.0, 0.0, 0.0), "val-rock": (3.0, 0.0, 0.0)}})
    later["policy_spec"] = later["policy"]
    later.loc[later.policy == MID_MID, "reward"] += 1000.0           # must not replace the first's
    later = pd.concat([later, later[later.surface_family == "val-rock"].assign(surface_family="val-step")])
    first.to_csv(tmp_path / "a.csv", index=False)
    later.to_csv(tmp_path / "b.csv", index=False)
    joined = join_tables([tmp_path / "a.csv", tmp_path / "b.csv"])
    assert set(joined.surface_family) == {"val-flat", "val-rock"}
    assert len(joined[joined.policy == MID_MID]) == 2 * EPISODES
    assert paired(joined, "late", MID_MID, "reward").mean == pytest.approx(7.0 / 2 + 3.0 / 2)


def test_the_committed_memory_and_seed_finding_is_what_the_rule_says_of_its_tables():
    """research/student-with-memory.md: the rule over the window students and the shipped recipe's
    three seeds, from the committed validation tables, picks none and prints the page's table."""
    import importlib.util
    from pathlib import Path

    from vicdata.evaluation.paired import join_tables

    root = Path(__file__).resolve().parents[1]
    spec = importlib.util.spec_from_file_location("selection_probe", root / "research" / "probes" / "selection.py")
    probe = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(probe)
    t = join_tables([root / "research" / "selection" / "metrics.csv", root / "research" / "selection" / "more" / "metrics.csv"])
    candidates = ["bc-force-all", "bc-force-all-s1", "bc-force-all-s2", "bc-window-all-s0", "bc-window-all-s1",
                  "bc-window-all-s2", "bc-window-flat4-s0"]
    pick, verdicts = select(t, candidates)
    page = (root / "research" / "student-with-memory.md").read_text()
    assert pick is None and "**Pick: none.**" in page
    assert probe.verdict_table(verdicts, SelectionRule()).split("\n\n")[0] in page
    assert (verdicts[verdicts.family == "val-flat"]["dominated_by"] != "").all()
    assert verdicts[verdicts.family != "val-flat"]["passes"].all()
