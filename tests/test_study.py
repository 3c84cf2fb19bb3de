"""The study's pieces: joined surface sets, the observable-frames rule, the flight-like sensor
model, the domination rule and the STUDY.md report on a synthetic metrics table (the shipping
rule: tests/test_shipping.py)."""
import dataclasses
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from vicdata.config import SimConfig
from vicdata.evaluation.paired import dominated_by, paired, verdict
from vicdata.evaluation.run import EvalConfig
from vicdata.features.contact import RATIO_MIN_NORMAL, contact_frame_wrench
from vicdata.features.pipeline import FeaturePipeline
from vicdata.flight.synth import FlightModel
from vicdata.learn.data import TrainingDataError, load_frames, observable_mask, sliding_mask
from vicdata.policies import ConstantPolicy
from vicdata.sim.batched import run_batch
from vicdata.sim.sensors import FLIGHT_LIKE_SENSORS, SensorModel
from vicdata.study import FLIGHT_LIKE, HELDOUT, StudyConfig, lowpass_twin
from vicdata.study.report import NOT_PAIRED, criterion_section, two_axes_lines, write_study
from vicdata.study.run import STAGE, _job_key, _same_evaluation, _same_model, _weights
from vicdata.surfaces import SurfaceError, load_surfaces


def test_joined_surface_sets_keep_order_and_refuse_repeats():
    joined = load_surfaces("train-flat+train-step+train-rock")
    parts = [load_surfaces(s) for s in ("train-flat", "train-step", "train-rock")]
    assert [s.name for s in joined] == [s.name for p in parts for s in p]
    with pytest.raises(SurfaceError, match="repeat.*train-flat-0"):
        load_surfaces("train-flat+train-flat")
    with pytest.raises(SurfaceError, match="nowhere"):
        load_surfaces("train-flat+nowhere")


def test_observable_frames_drop_only_resting_contact_before_the_slide():
    fps, slide = 100, 3.5
    t = np.arange(600) / fps
    contact = ((t > 2.3) & ~((t > 4.0) & (t < 4.2))).astype(float)      # touches at 2.3 s, hops at 4.0 s
    cols = {"action": np.zeros((600, 2)), "privileged.in_contact": contact[:, None]}
    obs, sl = observable_mask(cols, slide, fps), sliding_mask(cols, slide, fps)
    assert obs[t < 2.3].all()                                  # free flight: no force, known gains
    assert not obs[(t > 2.3) & (t < slide)].any()              # resting contact: friction not yet felt
    assert obs[t >= slide].all()                               # sliding, and the hop
    assert not sl[t < slide].any() and not sl[(t > 4.0) & (t < 4.2)].any()


def test_flight_like_sensor_model_vibrates_and_drifts_only_when_asked():
    wall = load_surfaces("eval-3patch")[0]
    base = SimConfig().replace(task=dict(duration_s=3.0))
    shaky = base.replace(task=dict(ft_vibration=0.15, imu_vibration=0.6, ft_bias_walk=0.03))
    rec = lambda b, obs, a, terms: {"wrench": obs["wrench"].copy(), "accel": obs["imu_accel"].copy(),  # noqa: E731
                                    "pos": obs["position"].copy()}
    (a,) = run_batch([wall], [5], ConstantPolicy(0.5, 0.5), base, record=rec)
    (b,) = run_batch([wall], [5], ConstantPolicy(0.5, 0.5), shaky, record=rec)
    (c,) = run_batch([wall], [5], ConstantPolicy(0.5, 0.5), shaky, record=rec)
    np.testing.assert_array_equal(b.steps["wrench"], c.steps["wrench"])     # same seed, same noise
    free = slice(10, 50)                                                     # hover: the true wrench is smooth
    d_acc = b.steps["accel"][free, 2] - a.steps["accel"][free, 2]
    assert 0.3 < np.abs(d_acc).max() <= 0.6 + 0.05                           # the 0.6 m/s^2 vibration
    d_f = b.steps["wrench"][free, 0] - a.steps["wrench"][free, 0]
    assert 0.05 < np.abs(d_f).max() < 0.15 + 0.1                              # 0.15 N plus a small drift
    assert np.abs(b.steps["pos"][:5] - a.steps["pos"][:5]).max() < 1e-9      # sensing only, same physics at first


def test_one_sensor_model_for_the_simulator_the_flights_and_the_noisy_recipe():
    """The flight-like sensor model is defined once (vicdata.sim.sensors) and carried by the
    study's evaluation sim, the synthetic flights and the train-all-noisy recipe (a YAML file that
    cannot import it); the default sim is noise-free; one reading corrupted by hand. Fails if
    one of them restates the model with other numbers, or if the model's formula changes."""
    sim = SimConfig().replace(**FLIGHT_LIKE)
    assert SensorModel.of(sim.task) == FLIGHT_LIKE_SENSORS == FlightModel().sensors
    assert SimConfig().replace(actuator=FlightModel().actuator).actuator == sim.actuator
    assert sim.actuator.model == "lag"
    recipe = Path(__file__).parents[1] / "datasets" / "train-all-noisy" / "recipe.yaml"
    noisy = SimConfig.from_dict(yaml.safe_load(recipe.read_text())["generate"]["sim"])
    assert SensorModel.of(noisy.task) == FLIGHT_LIKE_SENSORS
    quiet = SensorModel.of(SimConfig().task)
    assert not quiet.white and not quiet.vibrating
    wrench, accel, gyro = np.zeros((1, 6)), np.zeros((1, 3)), np.zeros((1, 3))
    ones = np.ones((1, 3))
    FLIGHT_LIKE_SENSORS.apply(wrench, accel, gyro, np.array([np.pi / 2]), np.full((1, 3), 0.2), (ones,) * 4)
    np.testing.assert_allclose(accel, [[0.05 + 0.18, 0.05 + 0.18, 0.05 + 0.6]])     # noise + vibration (0.3, 0.3, 1)
    np.testing.assert_allclose(gyro, [[0.004] * 3])
    np.testing.assert_allclose(wrench, [[0.05 + 0.2 + 0.15 * np.cos(0.7)] * 3 + [0.004] * 3])   # F/T 0.7 rad ahead
    assert FLIGHT_LIKE_SENSORS.bias_steps(0.01, ones)[0, 0] == pytest.approx(0.03 * 0.1)


def _table():
    rng = np.random.default_rng(0)
    rows = []
    ctrls = {"BC + PPO": (0.010, 2.0, 0.1, -50), "teacher": (0.010, 1.9, 0.1, -48), "BC": (0.011, 2.2, 0.1, -60),
             "direct RL": (0.02, 8.0, 0.5, -400), "RL teacher": (0.010, 1.8, 0.2, -45), "BC, low-pass inputs": (0.011, 2.5, 0.1, -70),
             "BC, flat only": (0.011, 2.4, 0.3, -80), "BC, step only": (0.011, 2.6, 0.2, -90),
             "BC, rock only": (0.011, 2.3, 0.1, -65)}
    for kl in ("low", "mid", "high"):
        for ka in ("low", "mid", "high"):
            ctrls[f"const {kl} k_l / {ka} k_a"] = (0.008 + 0.01 * ("low", "mid", "high").index(kl),
                                                  1.5 + 5 * ("low", "mid", "high").index(kl), 0.5, -100)
    for fam in HELDOUT:
        for name, (p, a, o, r) in ctrls.items():
            for e in range(3):
                rows.append({"policy": name, "controller": name, "policy_spec": name, "surface_family": fam,
                             "surface": f"{fam}-{e}", "episode": e, "position_rmse_m": p * (1 + 0.01 * rng.random()),
                             "attitude_rmse_deg": a, "high_friction_pitch_deg": a * 1.2, "out_of_contact_s": o, "contact_loss_s": o,
                             "contact_losses": 10 * o, "pitch_rate_rms_dps": 5.0,
                             "reward": r + rng.random(), "gain_smoothness": 0.1, "unstable": False, "error": ""})
    return pd.DataFrame(rows)


def test_domination_rule_is_judged_on_paired_intervals():
    """A constant dominates only if it is significantly better (paired 95 % interval) in one
    key and significantly worse in none; equal or noisy-but-tied controllers do not."""
    rng = np.random.default_rng(1)
    rows = []
    for e in range(8):
        base = {"surface_family": "f", "surface": f"w{e}", "episode": e, "seed": e}
        noise = 0.01 * rng.standard_normal()
        for name, att, pos in (("me", 1.0, 1.0), ("better", 0.5, 1.0), ("equal", 1.0, 1.0),
                               ("tied", 1.0 + 0.3 * (-1) ** e, 1.0), ("worse", 1.0, 2.0)):
            rows.append({**base, "policy": name, "position_rmse_m": pos + noise, "attitude_rmse_deg": att + noise,
                         "contact_loss_s": 0.0})
    t = pd.DataFrame(rows)
    keys = ("position_rmse_m", "attitude_rmse_deg", "contact_loss_s")
    assert dominated_by(t, "me", keys, ["better", "equal", "tied", "worse"]) == ["better"]
    assert dominated_by(t, "worse", keys, ["me", "better", "equal", "tied"]) == ["me", "better", "equal", "tied"]
    d = paired(t, "tied", "me", "attitude_rmse_deg")
    assert d.n == 8 and d.mean == pytest.approx(0.0, abs=1e-12) and d.sign() == 0
    assert verdict(paired(t, "better", "me", "attitude_rmse_deg"), higher_is_better=False) == "better"
    assert verdict(d, higher_is_better=False) == "tied"


def test_study_report_states_every_comparison(tmp_path):
    main = _table()
    flight = main[main.controller.isin(["BC", "BC, rock only"])].copy()
    curves = {"BC + PPO": pd.DataFrame({"timesteps": [0, 100, 200], "return": [-60, -55, -50]}),
              "direct RL": pd.DataFrame({"timesteps": [0, 100, 200], "return": [-900, -700, -400]}),
              "RL teacher": pd.DataFrame({"timesteps": [100, 200], "return": [-300, -45]})}
    budget = {"BC": {"labelled": 1000, "rl_steps": 0}, "BC + PPO": {"labelled": 1000, "rl_steps": 200},
              "direct RL": {"labelled": 0, "rl_steps": 1200}, "RL teacher": {"labelled": 0, "rl_steps": 200}}
    text = write_study(main, flight, curves, StudyConfig(), tmp_path / "study", tmp_path, budget=budget,
                       minutes=1.0, log=["x"])
    for head in ("## (a)", "## (b)", "## (c)", "## (d)", "## (e)", "## (f)"):
        assert head in text
    assert "## The price of no preview" not in text              # no teacher:reactive in this table
    # every table of means says it is not paired; the criterion's three (the verdict, return beside it,
    # (c)'s verdict) are paired by construction
    assert text.count("\n|---") - 3 == text.count(NOT_PAIRED) == 8
    assert text.count("| controller | heldout-flat | heldout-step | heldout-rock | no constant as good everywhere |") == 2
    assert "## The verdict in the study's terms" in text
    assert "vicdata study --out eval" in text
    # budgets in the same units on every side of (c)
    assert "- BC: 1,000 teacher-labelled + 0 RL = 1,000 simulator steps" in text
    assert "- direct RL: 0 teacher-labelled + 1,200 RL = 1,200 simulator steps" in text
    assert "- RL teacher: 0 teacher-labelled + 200 RL = 200 simulator steps" in text
    assert "RL teacher − teacher: +" in text                    # -45 vs -48: higher, paired
    assert "(a) and (b) show 'BC'" in text                      # +10 on every suite, but one seed of three
    # claims are paired differences with their interval and a generated verdict
    assert "BC + PPO − BC: +" in text and "(paired, n = 3) → **higher**" in text
    assert "BC, low-pass inputs − BC: -" in text and "→ **lower**" in text
    assert lowpass_twin("paper6") == "paper6-nolowpass" and lowpass_twin("paper6-nolowpass") == "paper6"
    assert lowpass_twin("paper6-rough") == "paper6-rough-lowpass" and lowpass_twin("paper6-rough-lowpass") == "paper6-rough"
    assert lowpass_twin("paper6-force") == "paper6-force-lowpass" and lowpass_twin("paper6-towers") == "paper6-towers-lowpass"
    assert "'BC, low-pass inputs' reads `paper6-force-lowpass`" in text          # (d) names both feature sets
    # the constant "const low k_l / low k_a" has a lower position RMSE, but a worse attitude: not dominated
    assert "dominated by: none" in text and "a higher return than every one" in text
    for png in ("a_high_friction_tilt", "b_scatter", "c_learning_curves", "d_lowpass", "e_flight_like", "f_families"):
        assert (tmp_path / "study" / f"{png}.png").stat().st_size > 5000
        assert f"study/{png}.png" in text
    # the RL teacher against the handcrafted one on validation walls, where the catalogue's teacher is chosen
    val = main[main.controller.isin(["teacher", "RL teacher"])].copy()
    val["surface_family"] = val["surface_family"].str.replace("heldout", "val")
    text = write_study(main, flight, curves, StudyConfig(), tmp_path / "study3", tmp_path, budget=budget,
                       minutes=1.0, log=["x"], validation=val)
    assert "- val-flat (3 walls): RL teacher − teacher: +" in text
    assert "→ the RL teacher is higher on every validation family" in text
    # a fine-tuned student that fails the shipping rule is not the one (a) and (b) show
    worse = main.copy()
    worse.loc[worse.controller == "BC + PPO", "reward"] -= 15.0
    text = write_study(worse, flight, curves, StudyConfig(), tmp_path / "study2", tmp_path, budget=budget,
                       minutes=1.0, log=["x"])
    assert "(a) and (b) show 'BC'" in text and "- heldout-flat: BC tilt" in text and "not met" in text
    # (g): LeRobot policies paired with the MLP on the same episodes, with their times beside them
    assert "## (g)" not in text
    g = main[main.controller == "BC"].copy()
    g["controller"] = g["policy"] = "ACT (LeRobot)"
    g["reward"] = g["reward"] - 30.0
    step = {"mean_ms": 1.5, "p99_ms": 4.0, "max_ms": 7.0, "steps": 1490}
    info = {"ACT (LeRobot)": {"train_s": 1500.0, "step": step, "args": ["--policy.type=act"], "update_s": 0.5},
            "BC": {"train_s": 900.0, "step": {**step, "mean_ms": 0.4}},
            "_terms": {"episodes": 4, "by": {"ACT (LeRobot)": {"heldout-flat": {"r_attitude": -29.5, "r_action": -137.0}}}}}
    text = write_study(main, flight, curves, StudyConfig(), tmp_path / "study4", tmp_path, budget=budget,
                       minutes=1.0, log=["x"], lerobot=(g, info))
    assert "## (g)" in text and "- ACT (LeRobot): `--policy.type=act`" in text
    assert "| ACT (LeRobot) | 1500 | 0.50 | 1.50 | 4.00 | 7.00 |" in text
    assert "| BC | 900 (BC + DAgger rollouts) | — | 0.40" in text
    assert "- heldout-rock: ACT (LeRobot) − BC: -30" in text and "(paired, n = 3) → **lower**" in text
    assert "3,000 updates at batch 64 (192,000 samples)" in text
    assert "| controller | suite | r_attitude | r_action |" in text and "| ACT (LeRobot) | heldout-flat | -29.5 | -137.0 |" in text
    assert (tmp_path / "study4" / "g_lerobot.png").stat().st_size > 5000


def _hand_table():
    """Three episodes per held-out suite with numbers a paired difference is easy to do by hand:
    every controller's return carries the wall's effect 3 j (j = -1, 0, 1 for episodes 0, 1, 2,
    cancelled by pairing); BC's return has 1.5 j more (so X - BC has sd 1.5 and a 95 % half-width
    t(0.975, 2) 1.5 / sqrt 3 = 4.3027 * 0.866 = 3.73); the mid/mid constant's high-friction tilt
    and contact lost vary by 0.5 j and 0.05 j (half-widths 1.24 and 0.124), the RL teacher's
    contact lost by 0.05 j (+0.1 over the teacher's with a half-width 0.124: tied); every other
    difference is the same on each episode (half-width 0)."""
    ctrls = {"BC + PPO": (0.010, 2.0, 0.1, -50), "teacher": (0.010, 1.9, 0.1, -48), "BC": (0.011, 2.2, 0.1, -60),
             "direct RL": (0.02, 8.0, 0.5, -400), "RL teacher": (0.010, 1.8, 0.2, -45),
             "BC, low-pass inputs": (0.011, 2.5, 0.1, -70), "BC, flat only": (0.011, 2.4, 0.3, -80),
             "BC, step only": (0.011, 2.6, 0.2, -90), "BC, rock only": (0.011, 2.3, 0.1, -65),
             "teacher:reactive": (0.010, 2.0, 0.4, -52)}
    levels = ("low", "mid", "high")
    for i, kl in enumerate(levels):
        for k, ka in enumerate(levels):
            ctrls[f"const {kl} k_l / {ka} k_a"] = (0.008 + 0.01 * i, 1.5 + 5 * i, 0.5, -100 - 3 * i - k)
    rows = []
    for fam in HELDOUT:
        for name, (p, a, o, r) in ctrls.items():
            for e, j in enumerate((-1, 0, 1)):
                mid = name == "const mid k_l / mid k_a"
                rows.append({"policy": name, "controller": name, "policy_spec": name, "surface_family": fam,
                             "surface": f"{fam}-{e}", "episode": e, "position_rmse_m": p, "attitude_rmse_deg": a,
                             "high_friction_pitch_deg": 1.2 * a + (0.5 * j if mid else 0.0), "out_of_contact_s": o,
                             "contact_loss_s": o + (0.05 * j if mid or name == "RL teacher" else 0.0),
                             "contact_losses": 10 * o,
                             "pitch_rate_rms_dps": 5.0, "reward": r + 3 * j + (1.5 * j if name == "BC" else 0.0),
                             "gain_smoothness": 0.1, "unstable": False, "error": ""})
    return pd.DataFrame(rows)


def test_study_report_numbers_match_a_hand_built_table(tmp_path):
    """Every section's table rows and paired claims, against the numbers worked out by hand from
    ``_hand_table`` (the means, the differences and their t intervals, the shipping rule's
    verdict). Fails if a table shows another column, controller or mean, if a claim pairs the
    wrong controllers, subtracts the wrong way or loses its interval, or if a section's words
    stop following from its numbers."""
    main = _hand_table()
    flight = main[main.controller == "BC"].copy()
    noisy = main[main.controller == "BC"].copy()
    noisy["controller"] = noisy["policy"] = "BC, noisy training"
    noisy["reward"] = -55.0 + 3.0 * (noisy["episode"] - 1)          # +5 on BC, less BC's 1.5 j
    noisy["attitude_rmse_deg"], noisy["high_friction_pitch_deg"] = 2.1, 2.52
    flight = pd.concat([flight, noisy], ignore_index=True)
    curves = {"BC + PPO": pd.DataFrame({"timesteps": [0, 100], "return": [-60, -50]})}
    budget = {"BC": {"labelled": 1000, "rl_steps": 0}, "BC + PPO": {"labelled": 1000, "rl_steps": 200},
              "direct RL": {"labelled": 0, "rl_steps": 1200}, "RL teacher": {"labelled": 0, "rl_steps": 200}}
    text = write_study(main, flight, curves, StudyConfig(), tmp_path / "study", tmp_path, budget=budget,
                       minutes=1.0, log=["x"])
    consts = [f"const {a} k_l / {b} k_a" for a in ("low", "mid", "high") for b in ("low", "mid", "high")]
    lines = set(text.splitlines())
    expected = [
        # (a): the shipped student (BC: one fine-tuned seed cannot meet the three-seed rule of (c)),
        # the teacher, the nine constants
        "| mean |pitch| [deg] | BC | teacher | " + " | ".join(consts) + " |",
        "| heldout-flat | 2.64 | 2.28 | 1.80 | 1.80 | 1.80 | 7.80 | 7.80 | 7.80 | 13.80 | 13.80 | 13.80 |",
        "| heldout-rock | 0.100 | 0.100 | " + " | ".join(["0.500"] * 9) + " |",
        "- heldout-step: BC tilt 2.64° = 0.34× mid/mid (7.80°); BC − const mid k_l / mid k_a: -5.16 ± 1.2 "
        "(paired, n = 3) → **lower**; contact lost BC − const mid k_l / mid k_a: -0.4 ± 0.12 (paired, n = 3) → **less**; "
        "no constant keeps contact (mean contact lost ≤ 0.23 s).",          # every constant loses 0.5 s
        # (b): means on heldout-rock, the closest constant by return (low/low, -100) and domination
        "| BC | -60.0 | 0.0110 | 2.20 | 2.64 | 0.100 | 1.0 | 5.0 | 0.100 | 0.00 |",
        "| const mid k_l / high k_a | -105.0 | 0.0180 | 6.50 | 7.80 | 0.500 | 5.0 | 5.0 | 0.100 | 0.00 |",
        "- heldout-flat: a higher return than every one; against the closest (const low k_l / low k_a): +40 ± 3.7 "
        "(paired, n = 3) [higher]; dominated by: none; unstable episodes: 0.",
        # (c): returns, the paired claims (+10, interval 6.3 to 13.7: higher on every suite)
        "| BC | -60.0 | -60.0 | -60.0 |", "| direct RL | -400.0 | -400.0 | -400.0 |", "| RL teacher | -45.0 | -45.0 | -45.0 |",
        "| RL teacher | 0.200 | 0.200 | 0.200 |",
        "- heldout-rock: BC + PPO − BC: +10 ± 3.7 (paired, n = 3) → **higher**; direct RL − BC + PPO: -350 ± 0 "
        "(paired, n = 3) → **lower**; RL teacher − teacher: +3 ± 0 (paired, n = 3) → **higher**; contact lost "
        "RL teacher − teacher: +0.1 ± 0.12 (paired, n = 3) → **tied**.",
        # (d)
        "| heldout-flat | BC, low-pass inputs | -70.0 | 2.50 | 3.00 | 0.100 | 0.100 | 0.00 |",
        "- heldout-step: BC, low-pass inputs − BC: -10 ± 3.7 (paired, n = 3) → **lower**.",
        # (e): the flight-like evaluation's own table
        "| heldout-rock | BC, noisy training | -55.0 | 2.10 | 2.52 | 0.100 | 0.00 |",
        "- heldout-flat: BC, noisy training − BC: +5 ± 3.7 (paired, n = 3) → **higher**.",
        # (f)
        "| heldout-step | BC, step only | -90.0 | 2.60 | 0.200 | 0.00 |",
        "- heldout-flat: BC, flat only − BC: -20 ± 3.7 (paired, n = 3) → **lower**.",
        "- heldout-rock: BC, rock only − BC: -5 ± 3.7 (paired, n = 3) → **lower**.",
        # the price of no preview: teacher -48, reactive -52 (contact 0.4), the shipped BC -60 (+1.5 j)
        "| teacher − teacher:reactive | " + " | ".join(["+4.0 ± 0.0 / -0.300 ± 0.000"] * 3) + " |",
        "| teacher:reactive − BC | " + " | ".join(["+8.0 ± 3.7 / +0.300 ± 0.000"] * 3) + " |",
        "| teacher − BC | " + " | ".join(["+12.0 ± 3.7 / +0.000 ± 0.000"] * 3) + " |",
    ]
    missing = [e for e in expected if e not in lines]
    assert not missing, "\n".join(missing)
    # by hand: BC + PPO's tilt 2.4 vs BC's 2.64 (flat) and its 10 mm / 2.0° vs 11 mm / 2.2° (rock) are
    # better; every pitch rate is 5.0, so steps tie BC and fail the criterion against mid/mid
    assert ("Fine-tuning rule (over 3 training seeds, each passing the criterion on every held-out family, "
            "non-inferior to BC on every headline metric (10 %), better on ≥ 2 families, contact within 0.115 s): "
            "BC + PPO: fails the criterion on heldout-step; better than BC on heldout-flat, heldout-rock (fails). "
            "→ not met (1 of the 3 seeds it needs): BC stays.") in text


def test_study_verdict_judges_each_seed_by_the_criterion_worked_by_hand(tmp_path):
    """The verdict section on ``_hand_table`` with a second training seed and one constant that
    keeps contact on rock. By hand: BC's pitch-rate RMS 4 against everyone's 5 passes steps
    (-1 ± 0 below 0); its tilt 2.64 against mid/mid's 7.8 + 0.5 j passes flat walls (-5.16 ± 1.24);
    on rock its 11 mm and 2.2° are below mid/mid's 18 mm and 6.5°, and mid k_l / low k_a (18 mm,
    contact lost 0.1 s, the only constant that keeps contact) is 7 mm worse (-0.007 ± 0, margin
    1.8 mm): BC passes everything. Seed 1 is BC with 10° more tilt, 12.64 > 7.8 on flat walls:
    it fails there only. The teacher's pitch rate 5 ties mid/mid's: it fails steps."""
    main = _hand_table()
    main.loc[main.controller == "BC", "pitch_rate_rms_dps"] = 4.0
    feasible = (main.controller == "const mid k_l / low k_a") & (main.surface_family == "heldout-rock")
    main.loc[feasible, "contact_loss_s"] = 0.1
    seed = main[main.controller == "BC"].assign(controller="BC, seed 1", policy="BC, seed 1")
    seed.loc[seed.surface_family == "heldout-flat", "high_friction_pitch_deg"] += 10.0
    main = pd.concat([main, seed], ignore_index=True)
    text = "\n".join(criterion_section(main, "BC", StudyConfig(bc_seeds=(1,))))
    lines = set(text.splitlines())
    for row in ["| BC | **pass** | **pass** | **pass** | yes |",
                "| BC, seed 1 | fail: high_friction_pitch_deg vs const mid k_l / mid k_a +4.84 ± 1.2 (not below 0) "
                "| **pass** | **pass** | yes |",
                "| teacher | **pass** | fail: pitch_rate_rms_dps vs const mid k_l / mid k_a +0 ± 0 (not below 0) | **pass** | yes |",
                "→ 1 of 2 training seeds of the recipe pass every held-out family ('BC, seed 1' fails heldout-flat)."]:
        assert row in lines, row
    rock = two_axes_lines(main[main.surface_family == "heldout-rock"], "BC",
                          [c for c in dict.fromkeys(main.controller) if c.startswith("const")])
    assert ("- better in position: const low k_l / low k_a (8.0 mm, 1.50°, contact lost 0.500 s: leaves the wall), "
            "const low k_l / mid k_a (8.0 mm, 1.50°, contact lost 0.500 s: leaves the wall), const low k_l / high k_a "
            "(8.0 mm, 1.50°, contact lost 0.500 s: leaves the wall); BC − the best constant that keeps contact "
            "(const mid k_l / low k_a): -0.007 ± 0 (paired, n = 3) → **non-inferior** (margin +0.0018).") in rock
    assert rock[-1].startswith("- better on both axes (lower left of BC in the scatter): const low k_l / low k_a")


def test_friction_ratio_source_is_friction_over_normal_while_pressing():
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (3, 1))
    # sensor-frame wrench: the wall pushes the tool back along -x (normal) and down (friction)
    wrench = np.array([[2.0, 0.0, 0.8, 0, 0, 0], [0.1, 0.0, 0.5, 0, 0, 0], [1.0, 0.0, 5.0, 0, 0, 0]])
    c = contact_frame_wrench(wrench, quat, tool_mass=0.0, tool_arm=0.0)
    assert c["normal"][0] > RATIO_MIN_NORMAL
    np.testing.assert_allclose(c["ratio"][0], c["friction"][0] / c["normal"][0])
    assert c["ratio"][1] == 0.0                      # 0.1 N: not pressing
    assert abs(c["ratio"][2]) == 1.5                 # clipped (an impact, not Coulomb)


def test_unknown_frame_rule_is_refused_by_name(tiny_dataset):
    with pytest.raises(TrainingDataError, match="frames 'bogus': expected one of sliding, observable, all"):
        load_frames(tiny_dataset, FeaturePipeline.named("paper6"), "train", "bogus")


def test_a_cached_evaluation_is_reused_only_for_the_same_weights(tmp_path):
    """Breaks if the study reuses an evaluation of a model retrained under the same path (the
    cache compared only the config), or stops reusing one whose weights are unchanged."""
    model = tmp_path / "bc"
    model.mkdir()
    (model / "config.json").write_text("{}")
    (model / "model.safetensors").write_bytes(b"weights-1")
    cfg = EvalConfig(policies=("teacher", str(model)), surfaces=("heldout-flat",), episodes=2, seed=0)
    out = tmp_path / "eval"
    out.mkdir()
    (out / "eval.json").write_text(json.dumps({"config": json.loads(json.dumps(dataclasses.asdict(cfg)))}))
    (out / "metrics.csv").write_text("policy\n")
    assert _same_evaluation(out, cfg)                               # before weights were recorded: as it is
    (out / STAGE).write_text(json.dumps({"seconds": 1.0, "weights": _weights(cfg.policies)}))
    assert list(_weights(cfg.policies)) == [str(model)] and _same_evaluation(out, cfg)
    (model / "model.safetensors").write_bytes(b"weights-2")          # retrained under the same path
    assert not _same_evaluation(out, cfg)
    assert not _same_evaluation(out, dataclasses.replace(cfg, episodes=3))


EXPECTED = Path(__file__).parent / "data"
"""``study_report_expected.md`` (every section of STUDY.md) and ``study_report_expected_lean.md``
(the other branch of each choice), rendered from :func:`_report_inputs` by the report as it was
before it was split into one function per section."""


def _report_inputs(lean: bool = False) -> dict:
    """The arguments of ``write_study`` (but the folders) from :func:`_hand_table`. Full: a
    fine-tuned student, the reactive teacher (the price of no preview), the mid/mid constant,
    validation walls on which the RL teacher is higher, two LeRobot policies (one without recorded
    times) and the reward's terms. Lean: no fine-tuned student (``--shipped`` named instead), no
    reactive teacher, no mid/mid constant, other feature sets and DAgger rollouts, an RL teacher
    lower on one validation family, one LeRobot policy reading the MLP's inputs, no terms."""
    main = _hand_table()
    bc = main[main.controller == "BC"]
    no_dagger = bc.assign(controller="BC, no DAgger", policy="BC, no DAgger", reward=bc["reward"] - 2.0)
    main = pd.concat([main, no_dagger], ignore_index=True)
    cfg = StudyConfig()
    if lean:
        main = main[~main.controller.isin(["BC + PPO", "teacher:reactive", "const mid k_l / mid k_a"])].copy()
        main.loc[main.controller == "BC, low-pass inputs", ["controller", "policy"]] = "BC, no low-pass"
        cfg = StudyConfig(features="paper6", lerobot_features="paper6", dagger_rollout="deployed",
                          shipped="models/bc-ppo-x")
    bc = main[main.controller == "BC"]
    noisy = bc.assign(controller="BC, noisy training", policy="BC, noisy training",
                      reward=-55.0 + 3.0 * (bc["episode"] - 1), attitude_rmse_deg=2.1, high_friction_pitch_deg=2.52)
    flight = pd.concat([bc, noisy], ignore_index=True)
    curves = {"BC + PPO": pd.DataFrame({"timesteps": [0, 100, 200], "return": [-60, -55, -50]}),
              "direct RL": pd.DataFrame({"timesteps": [0, 100, 200], "return": [-900, -700, -400]}),
              "RL teacher": pd.DataFrame({"timesteps": [100, 200], "return": [-300, -45]})}
    budget = {"BC": {"labelled": 1000, "rl_steps": 0}, "BC + PPO": {"labelled": 1000, "rl_steps": 200},
              "direct RL": {"labelled": 0, "rl_steps": 1200}, "RL teacher": {"labelled": 0, "rl_steps": 200}}
    if lean:
        del budget["BC + PPO"]
    validation = main[main.controller.isin(["teacher", "RL teacher"])].copy()
    validation["surface_family"] = validation["surface_family"].str.replace("heldout", "val")
    if lean:
        validation.loc[(validation.controller == "RL teacher") & (validation.surface_family == "val-step"),
                       "reward"] -= 10.0
    step = {"mean_ms": 1.5, "p99_ms": 4.0, "max_ms": 7.0, "steps": 1490}
    act = bc.assign(controller="ACT (LeRobot)", policy="ACT (LeRobot)", reward=bc["reward"] - 30.0,
                    gain_smoothness=0.4, contact_loss_s=0.3)
    info = {"ACT (LeRobot)": {"train_s": 1500.0, "step": step, "args": ["--policy.type=act"], "update_s": 0.5},
            "BC": {"train_s": 900.0, "step": {**step, "mean_ms": 0.4}}, "BC, no DAgger": {"step": {**step, "mean_ms": 0.3}}}
    lerobot = act
    if not lean:
        diffusion = bc.assign(controller="Diffusion (LeRobot)", policy="Diffusion (LeRobot)", reward=bc["reward"] + 4.0)
        lerobot = pd.concat([act, diffusion], ignore_index=True)
        info["Diffusion (LeRobot)"] = {"step": {**step, "mean_ms": 9.0}, "args": ["--policy.type=diffusion"]}
        info["_terms"] = {"episodes": 3, "by": {"ACT (LeRobot)": {"heldout-flat": {"r_attitude": -29.5, "r_action": -137.0},
                                                                  "heldout-rock": {"r_attitude": -20.25, "r_action": -99.0}}}}
    return dict(main=main.reset_index(drop=True), flight=flight, curves=curves, cfg=cfg, budget=budget,
                minutes=12.34, log=["datasets: reused", "students: 3 trained"], validation=validation,
                lerobot=(lerobot, info))


@pytest.mark.parametrize("lean, expected", [(False, "study_report_expected.md"), (True, "study_report_expected_lean.md")])
def test_study_report_is_the_pinned_text(tmp_path, lean, expected):
    """STUDY.md from fixed inputs, byte for byte: the text the report wrote before it was split by
    section. Fails on any change of a sentence, a number's format, a table or the order of the
    sections (regenerate the files only for an intended change of the page)."""
    inputs = _report_inputs(lean)
    text = write_study(figs=tmp_path / "study", out=tmp_path, **inputs)
    assert text == (EXPECTED / expected).read_text(encoding="utf-8")


def test_a_trained_model_is_reused_only_for_the_same_job_and_recipe(tmp_path):
    """A rerun with another recipe, another seed or another job trains again; the same one reuses."""
    model = tmp_path / "bc-all"
    model.mkdir()
    (model / "model.safetensors").write_bytes(b"weights")
    job = ("bc", "/data/train-all", "paper6-force", 8)
    key = _job_key(StudyConfig(), job)
    assert not _same_model(model, key)                              # no record of what it was trained for
    (model / STAGE).write_text(json.dumps({"seconds": 3.0, "job": key}))
    assert _same_model(model, key)
    assert _same_model(model, _job_key(StudyConfig(episodes=4, workers=1), job))      # evaluation settings only
    assert _same_model(model, _job_key(StudyConfig(bc_seeds=(3,)), job))            # which other seeds, not how
    for other in (StudyConfig(bc_expectile_flat=(0.5, 0.5)), StudyConfig(seed=3), StudyConfig(dagger_episodes=5)):
        assert not _same_model(model, _job_key(other, job))
    rl = ("rl", "/models/bc-all", False, 1000)
    assert _job_key(StudyConfig(), rl)["config"]["policy"] == "/models/bc-all"       # the fine-tuning config itself
    assert _job_key(StudyConfig(), rl) != _job_key(StudyConfig(select_surfaces="val-flat"), rl)
    assert not _same_model(model, _job_key(StudyConfig(), job + (1,)))
    assert not _same_model(tmp_path / "missing", key)


def test_family_datasets_name_known_families():
    from vicdata.errors import VicdataError

    StudyConfig(family_datasets={"flat": "train-flat"})
    with pytest.raises(VicdataError, match=r"^--family-datasets \{'ice': 'x'\}: expected a mapping of flat, step, rock"):
        StudyConfig(family_datasets={"ice": "x"})
