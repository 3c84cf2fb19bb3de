"""The shipping rule (vicdata.study.shipping) on hand-built tables whose paired intervals are known
in closed form.

Three held-out families, four episodes each. The nominal constant mid/mid (the only constant, so
also the best that keeps contact) has tilt 8°, pitch-rate RMS 20 °/s, position RMSE 20 mm and
attitude RMSE 8°, and loses 0.1 s of contact; the parent 'BC' has 2°, 10 °/s, 15 mm, 5° and 0.1 s.
A seed is the parent plus a difference per family and metric. A difference that is the same on
every episode has a zero-width interval; the differences d + s, d - s, d + s, d - s have mean d
and a 95 % half-width t(0.975, 3) * (2 s / sqrt 3) / sqrt 4 = 1.8374 s. Non-inferiority to the
parent allows 10 % of its mean (0.2°, 1 °/s, 1.5 mm, 0.5°); the contact bound is 1 % of the 11.5 s
slide, 0.115 s.
"""
import pandas as pd
import pytest

from vicdata.study.shipping import FinetuneRule, finetune_ships, judge_finetune, shipping_decision

T3 = 3.1824463052837078
"""t(0.975) at 3 degrees of freedom (four paired episodes)."""
HALF = T3 * (2 / 3 ** 0.5) / 2
"""Half-width of the 95 % interval per unit of spread s (differences d ± s, four episodes)."""
FAMILIES = ("heldout-flat", "heldout-step", "heldout-rock")
EPISODES = 4
METRICS = {"heldout-flat": ("high_friction_pitch_deg",), "heldout-step": ("pitch_rate_rms_dps",),
           "heldout-rock": ("position_rmse_m", "attitude_rmse_deg")}
MID = {"high_friction_pitch_deg": 8.0, "pitch_rate_rms_dps": 20.0, "position_rmse_m": 0.020, "attitude_rmse_deg": 8.0}
PARENT = {"high_friction_pitch_deg": 2.0, "pitch_rate_rms_dps": 10.0, "position_rmse_m": 0.015, "attitude_rmse_deg": 5.0}
BETTER = {"high_friction_pitch_deg": -0.2, "pitch_rate_rms_dps": -1.0, "position_rmse_m": -0.001,
          "attitude_rmse_deg": -0.3}
"""A seed 10 % or so better than the parent on every headline metric, the same on every episode."""


def spread(d: float, s: float) -> list[float]:
    """Four differences with mean d and half-width HALF * s."""
    return [d + s, d - s, d + s, d - s]


def episodes(name: str, base: dict, diff: dict | None = None, lost: dict | None = None, unstable=()) -> list[dict]:
    """Rows of ``name``: ``base`` plus ``diff[metric]`` (a number or four) on every family, contact
    0.1 s plus ``lost[family]``, ``unstable`` families with one unstable episode."""
    out = []
    for fam in FAMILIES:
        for e in range(EPISODES):
            row = {"surface_family": fam, "surface": f"{fam}-{e}", "episode": e, "controller": name,
                   "contact_loss_s": 0.1 + (lost or {}).get(fam, 0.0), "unstable": fam in unstable and e == 0,
                   "reward": -100.0}
            for metric, value in base.items():
                d = (diff or {}).get(metric, 0.0)
                row[metric] = value + (d[e] if isinstance(d, list) else d)
            out.append(row)
    return out


def table(*seeds) -> pd.DataFrame:
    """mid/mid, the parent and the seeds (``(name, diff, lost, unstable)``)."""
    rows = episodes("const mid k_l / mid k_a", MID) + episodes("BC", PARENT)
    for name, diff, *rest in seeds:
        rows += episodes(name, PARENT, diff, *rest)
    return pd.DataFrame(rows)


def test_the_rule_is_three_seeds_the_criterion_ten_percent_two_families_and_one_percent_of_the_slide():
    rule = FinetuneRule()
    assert (rule.seeds, rule.families_better, rule.non_inferiority) == (3, 2, 0.10)
    assert rule.parent_margin_s == pytest.approx(0.115) and rule.margin_s == pytest.approx(0.23)


def test_three_seeds_that_pass_the_criterion_and_beat_the_parent_everywhere_ship():
    t = table(*[(f"s{i}", BETTER) for i in range(3)])
    ok, rows = judge_finetune(t, "s0", "BC", by="controller")
    assert ok and rows["criterion"].all() and rows["better"].all() and rows["non_inferior"].all()
    ships, sentence = finetune_ships(t, ["s0", "s1", "s2"], "BC", by="controller")
    assert ships and sentence.endswith("→ the fine-tuned student replaces BC.")
    assert "s0: passes the criterion; better than BC on heldout-flat, heldout-step, heldout-rock (passes)" in sentence


def test_return_judges_nothing():
    t = table(*[(f"s{i}", BETTER) for i in range(3)])
    t.loc[t.controller.str.startswith("s"), "reward"] = -1000.0          # far lower return
    assert finetune_ships(t, ["s0", "s1", "s2"], "BC", by="controller")[0]


def test_better_on_one_family_is_not_enough_and_tied_is_not_better():
    tied_flat_step = {**BETTER, "high_friction_pitch_deg": 0.0, "pitch_rate_rms_dps": 0.0}
    ok, rows = judge_finetune(table(("s0", tied_flat_step)), "s0", "BC", by="controller")
    assert not ok and list(rows["better"]) == [False, False, True] and rows["non_inferior"].all()
    # rock is better only when both tracking axes are: attitude tied makes it not better
    ok, rows = judge_finetune(table(("s0", {**BETTER, "attitude_rmse_deg": 0.0})), "s0", "BC", by="controller")
    assert ok and list(rows["better"]) == [True, True, False]


@pytest.mark.parametrize("diff, non_inferior", [
    (0.19, True),                       # +0.19 within the 0.2 margin: not better, still non-inferior
    (0.21, False),                      # past it
    (spread(-0.1, 0.2), False),         # mean -0.1, upper bound -0.1 + 0.367 = 0.267 > 0.2
    (spread(-0.1, 0.1), True),          # upper bound -0.1 + 0.184 = 0.084
])
def test_non_inferiority_to_the_parent_is_judged_by_the_upper_end_of_the_interval(diff, non_inferior):
    ok, rows = judge_finetune(table(("s0", {**BETTER, "high_friction_pitch_deg": diff})), "s0", "BC", by="controller")
    assert bool(rows.iloc[0]["non_inferior"]) is non_inferior and ok is non_inferior
    if not non_inferior:
        assert "high_friction_pitch_deg" in rows.iloc[0]["not_non_inferior"]


@pytest.mark.parametrize("lost, high, passes", [
    (0.11, 0.11, True), (0.12, 0.12, False),                         # the same on every episode: no width
    (spread(0.05, 0.03), 0.05 + HALF * 0.03, True),                  # 0.105 < 0.115
    (spread(0.05, 0.04), 0.05 + HALF * 0.04, False),                 # 0.123
])
def test_contact_against_the_parent_is_judged_by_the_upper_end_of_its_interval(lost, high, passes):
    t = table(("s0", BETTER))
    extra = lost if isinstance(lost, list) else [lost] * EPISODES
    for e in range(EPISODES):
        t.loc[(t.controller == "s0") & (t.surface_family == "heldout-rock") & (t.episode == e), "contact_loss_s"] = \
            0.1 + extra[e]
    ok, out = judge_finetune(t, "s0", "BC", by="controller")
    rock = out.set_index("family").loc["heldout-rock"]
    assert rock["contact_high_s"] == pytest.approx(high) and bool(rock["contact_ok"]) is passes and ok is passes


def test_a_seed_that_fails_the_criterion_does_not_ship_however_it_compares_with_the_parent():
    t = table(("s0", BETTER, None, ("heldout-step",)))               # one unstable episode on steps
    ok, rows = judge_finetune(t, "s0", "BC", by="controller")
    assert not ok and list(rows["criterion"]) == [True, False, True] and rows["better"].all()
    assert "unstable" in rows.iloc[1]["criterion_reason"]
    sentence = finetune_ships(t, ["s0"], "BC", by="controller")[1]
    assert "s0: fails the criterion on heldout-step; better than BC on" in sentence


def test_fewer_than_three_seeds_and_students_without_episodes_do_not_ship():
    t = table(("s0", BETTER), ("s1", BETTER))
    ships, sentence = finetune_ships(t, ["s0", "s1"], "BC", by="controller")
    assert not ships and "(2 of the 3 seeds it needs): BC stays." in sentence
    assert shipping_decision(t, ["s0", "s1", "missing"], "BC", FAMILIES) == (
        False, "Fine-tuning rule: no episodes of s0, s1, missing → BC stays.")


def test_the_study_judges_only_the_suites_it_names():
    t = table(*[(f"s{i}", BETTER) for i in range(3)])
    other = t[t.surface_family == "heldout-flat"].assign(surface_family="heldout-other-flat", reward=-1e6)
    other.loc[other.controller.str.startswith("s"), "high_friction_pitch_deg"] += 5.0
    both = pd.concat([t, other], ignore_index=True)
    assert shipping_decision(both, ["s0", "s1", "s2"], "BC", FAMILIES)[0]
    assert not finetune_ships(both, ["s0", "s1", "s2"], "BC", by="controller")[0]
