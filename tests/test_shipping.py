"""The shipping rule (vicdata.study.shipping) on hand-built tables whose paired intervals are known
in closed form.

The parent 'BC' has return -100 and contact lost 0.1 s on every episode; a seed's episode is the
parent's plus a difference. Four episodes per suite: a difference that is the same on every
episode has a zero-width interval; the differences d + s, d - s, d + s, d - s have mean d and a
95 % half-width t(0.975, 3) * (2 s / sqrt 3) / sqrt 4 = 1.8374 s. The contact bound is 1 % of
the 11.5 s slide: 0.115 s.
"""
import pandas as pd
import pytest

from vicdata.study.shipping import (FinetuneRule, finetune_ships, judge_finetune, shipping_decision,
                                    shipping_ok, shipping_verdict)

T3 = 3.1824463052837078
"""t(0.975) at 3 degrees of freedom (four paired episodes)."""
HALF = T3 * (2 / 3 ** 0.5) / 2
"""Half-width of the 95 % interval per unit of spread s (differences d ± s, four episodes)."""
SUITES = ("a", "b", "c")
EPISODES = 4


def spread(d: float, s: float) -> list[float]:
    """Four differences with mean d and half-width HALF * s."""
    return [d + s, d - s, d + s, d - s]


def rows(name: str, gains: dict, lost: dict | None = None) -> list[dict]:
    """Episodes of ``name``: per suite, its return and contact-lost differences to the parent (a
    number: the same on every episode; a list: one per episode; contact 0 by default)."""
    out = []
    for fam in SUITES:
        g = gains[fam] if isinstance(gains[fam], list) else [gains[fam]] * EPISODES
        c = (lost or {}).get(fam, 0.0)
        c = c if isinstance(c, list) else [c] * EPISODES
        out += [{"surface_family": fam, "surface": f"{fam}{e}", "episode": e, "controller": name,
                 "reward": -100.0 + g[e], "contact_loss_s": 0.1 + c[e]} for e in range(EPISODES)]
    return out


def table(**seeds) -> pd.DataFrame:
    """The parent's episodes and those of each seed: ``name=(gains, lost)``."""
    parent = rows("BC", dict.fromkeys(SUITES, 0.0))
    return pd.DataFrame(parent + [r for name, spec in seeds.items() for r in rows(name, *spec)])


HIGHER_TWICE = ({"a": 8.0, "b": 8.0, "c": 0.0},)
"""+8 on a and b (interval [8, 8]), tied on c: the smallest pass."""


def test_the_rule_is_three_seeds_two_suites_and_one_percent_of_the_slide():
    rule = FinetuneRule()
    assert (rule.seeds, rule.suites_higher) == (3, 2)
    assert rule.margin_s == pytest.approx(0.01 * 11.5) == pytest.approx(0.115)


def test_three_seeds_higher_on_two_suites_lower_on_none_ship():
    t = table(s0=HIGHER_TWICE, s1=({"a": 5.0, "b": 3.0, "c": 1.0},), s2=({"a": 0.0, "b": 8.0, "c": 8.0},))
    ok, verdicts = judge_finetune(t, "s0", "BC", by="controller")
    assert ok and list(verdicts.verdict) == ["higher", "higher", "tied"]
    assert list(verdicts["return"]) == pytest.approx([8.0, 8.0, 0.0]) and list(verdicts.n) == [4, 4, 4]
    ships, text = finetune_ships(t, ["s0", "s1", "s2"], "BC", by="controller")
    assert ships
    assert text == ("Fine-tuning rule (over 3 training seeds, each higher than BC on ≥ 2 held-out suites, lower on "
                    "none, contact within 0.115 s): s0: higher on a, b (passes); s1: higher on a, b, c (passes); "
                    "s2: higher on b, c (passes). → the fine-tuned student replaces BC.")
    assert shipping_decision(t, ["s0", "s1", "s2"], "BC", SUITES) == (True, text)


def test_one_seed_lower_on_one_suite_does_not_ship():
    """s2 is +8 on a and b but -0.5 on c (interval [-0.5, -0.5]): lower, and that fails the seed
    however much it gains elsewhere."""
    t = table(s0=HIGHER_TWICE, s1=HIGHER_TWICE, s2=({"a": 8.0, "b": 8.0, "c": -0.5},))
    ok, verdicts = judge_finetune(t, "s2", "BC", by="controller")
    assert not ok and list(verdicts.verdict) == ["higher", "higher", "lower"]
    ships, text = finetune_ships(t, ["s0", "s1", "s2"], "BC", by="controller")
    assert not ships
    assert "s2: higher on a, b, lower on c (fails)" in text and text.endswith("→ not met: BC stays.")


def test_an_interval_that_holds_zero_is_tied_not_higher():
    """On b, s0's differences 5, -1, 5, -1 have mean +2 but half-width 3 * 1.8374 = 5.51: the
    interval [-3.5, 7.5] holds zero, so b is tied and s0 is higher on a only (one suite: fails).
    s1's 2.5, 1.5, 2.5, 1.5 have the same mean and half-width 0.92, [1.08, 2.92]: higher."""
    t = table(s0=({"a": 8.0, "b": spread(2.0, 3.0), "c": 0.0},), s1=({"a": 8.0, "b": spread(2.0, 0.5), "c": 0.0},),
              s2=HIGHER_TWICE)
    ok, verdicts = judge_finetune(t, "s0", "BC", by="controller")
    b = verdicts.set_index("family").loc["b"]
    assert b["return"] == pytest.approx(2.0) and b.return_half == pytest.approx(3.0 * HALF)
    assert b.verdict == "tied" and not ok
    ok1, verdicts1 = judge_finetune(t, "s1", "BC", by="controller")
    assert verdicts1.set_index("family").loc["b", "return_half"] == pytest.approx(0.5 * HALF)
    assert ok1 and list(verdicts1.verdict) == ["higher", "higher", "tied"]
    ships, text = finetune_ships(t, ["s0", "s1", "s2"], "BC", by="controller")
    assert not ships and "s0: higher on a (fails)" in text


@pytest.mark.parametrize("lost, high, passes", [
    (0.10, 0.10, True),                                  # +0.10 s on every episode: below 0.115
    (0.12, 0.12, False),                                 # +0.12 s on every episode: past it
    (spread(0.05, 0.03), 0.05 + 0.03 * HALF, True),      # mean +0.05, upper end 0.105
    (spread(0.05, 0.05), 0.05 + 0.05 * HALF, False),     # the same mean, upper end 0.142
])
def test_contact_is_judged_by_the_upper_end_of_its_interval(lost, high, passes):
    """Contact non-inferiority on suite a: the upper end of the paired interval of
    contact_loss_s (seed - parent) against 0.115 s; a mean below the bound is not enough."""
    t = table(s0=HIGHER_TWICE, s1=HIGHER_TWICE, s2=({"a": 8.0, "b": 8.0, "c": 0.0}, {"a": lost}))
    ok, verdicts = judge_finetune(t, "s2", "BC", by="controller")
    a = verdicts.set_index("family").loc["a"]
    assert a.contact_high_s == pytest.approx(high) and bool(a.contact_ok) == passes
    assert list(verdicts.verdict) == ["higher", "higher", "tied"]       # the returns alone would pass
    assert bool(ok) == passes
    ships, text = finetune_ships(t, ["s0", "s1", "s2"], "BC", by="controller")
    assert ships == passes
    assert ("s2: higher on a, b, contact not within 0.115 s of BC on a (fails)" in text) is not passes


def test_fewer_than_three_seeds_and_students_without_episodes_do_not_ship():
    t = table(s0=HIGHER_TWICE, s1=HIGHER_TWICE)
    ships, text = finetune_ships(t, ["s0", "s1"], "BC", by="controller")
    assert not ships and text.endswith("→ not met (2 of the 3 seeds it needs): BC stays.")
    assert shipping_ok(t, "s0", "BC", SUITES) is False
    assert "(1 of the 3 seeds it needs)" in shipping_verdict(t, "s0", "BC", SUITES)
    assert shipping_decision(t, ["s0", "s1", "s9"], "BC", SUITES) == (
        False, "Fine-tuning rule: no episodes of s0, s1, s9 → BC stays.")


def test_the_study_judges_only_the_suites_it_names():
    """Suite c (where s2 is lower) left out of the suites: s2 passes on a and b."""
    t = table(s0=HIGHER_TWICE, s1=HIGHER_TWICE, s2=({"a": 8.0, "b": 8.0, "c": -3.0},))
    assert not shipping_ok(t, ["s0", "s1", "s2"], "BC", SUITES)
    assert shipping_ok(t, ["s0", "s1", "s2"], "BC", ["a", "b"])


def test_fine_tuning_rule_needs_three_seeds_each_higher_on_two_suites_none_lower_contact_held():
    """The fine-tuning rule, from hand-built returns: BC -100 on every episode; a seed +8 on a and
    b (consistent) and noisy (tied) on c passes; +0 on b fails (one suite); -3 on c fails (a suite
    lower); 0.2 s more contact lost on a fails (margin 0.115 s); three passing seeds ship, two do not."""
    def rows_of(name, gain_a, gain_b, c_values, lost_a=0.0):
        rows = []
        for fam, tuned in (("a", [-100 + gain_a] * 8), ("b", [-100 + gain_b] * 8), ("c", c_values)):
            for e, r in enumerate(tuned):
                base = {"surface_family": fam, "surface": f"{fam}{e}", "episode": e, "seed": e}
                rows += [{**base, "controller": name, "reward": r + 0.01 * e + 0.001 * (-1) ** e,
                          "contact_loss_s": 0.1 + (lost_a if fam == "a" else 0.0) + 0.001 * (-1) ** e}]
        return rows

    noisy = [-100 + 20 + 60 * (-1) ** e for e in range(8)]
    parent = [{"surface_family": f, "surface": f"{f}{e}", "episode": e, "seed": e, "controller": "BC",
               "reward": -100.0 + 0.01 * e, "contact_loss_s": 0.1} for f in "abc" for e in range(8)]
    t = pd.DataFrame(parent + rows_of("s0", 8, 8, noisy) + rows_of("s1", 8, 0, noisy) + rows_of("s2", 8, 8, [-103] * 8)
                     + rows_of("s3", 8, 8, noisy, lost_a=0.2) + rows_of("s4", 9, 7, noisy) + rows_of("s5", 6, 6, noisy))
    assert FinetuneRule().margin_s == pytest.approx(0.115)
    ok, rows = judge_finetune(t, "s0", "BC", by="controller")
    assert ok and list(rows.verdict) == ["higher", "higher", "tied"] and rows.contact_ok.all()
    assert not judge_finetune(t, "s1", "BC", by="controller")[0]
    assert not judge_finetune(t, "s2", "BC", by="controller")[0]
    ok3, rows3 = judge_finetune(t, "s3", "BC", by="controller")
    assert not ok3 and list(rows3.contact_ok) == [False, True, True]
    ships, text = finetune_ships(t, ["s0", "s4", "s5"], "BC", by="controller")
    assert ships and text.endswith("→ the fine-tuned student replaces BC.")
    ships, text = finetune_ships(t, ["s0", "s4"], "BC", by="controller")
    assert not ships and "(2 of the 3 seeds it needs)" in text
    ships, text = finetune_ships(t, ["s0", "s2", "s3"], "BC", by="controller")
    assert not ships and "s2: higher on a, b, lower on c (fails)" in text
    assert "s3: higher on a, b, contact not within 0.115 s of BC on a (fails)" in text
    assert "(1 of the 3 seeds it needs)" in shipping_verdict(t, "s0", "BC", ["a", "b", "c"])
