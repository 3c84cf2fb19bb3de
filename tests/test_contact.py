"""The tip's contact as a physical spring-damper: stiffness in N/m, convergence in
the time step, and the contact metrics (hand-built tables, and rollouts that chatter or hold)."""
import numpy as np
import pandas as pd
import pytest
from conftest import flat_wall

from vicdata.evaluation.metrics import CONTACT_FLOOR_N, count_intervals, episode_metrics, lost_contact
from vicdata.policies import ConstantPolicy
from vicdata.sim.batched import run_batch
from vicdata.sim.table import step_table


def _metrics(policy, wall, cfg, seed=0):
    (r,) = run_batch([wall], [seed], policy, cfg)
    tab = step_table(r.steps, cfg)
    return episode_metrics(tab, r.steps, r.terminated, cfg.task.slide_start_s, cfg.task.contact_start_s,
                           cfg.task.control_dt), tab


@pytest.mark.parametrize("k_c", [500.0, 3000.0])
def test_contact_stiffness_is_the_configured_physical_value(nominal, k_c):
    """Pressed (no sliding) at k_l max: true force / penetration = k_c, and the controller's
    spring in series with it sets the force."""
    cfg = nominal.replace(task=dict(duration_s=6.0, settle_s=10.0), contact=dict(stiffness=k_c))
    _, tab = _metrics(ConstantPolicy(1.0, 0.5), flat_wall(0.4), cfg)
    late = tab[tab["time"] > 4.5]
    force, pen = late["contact_force_n"].mean(), -late["gap_m"].mean()
    print(f"k_c {k_c:.0f}: F {force:.3f} N, penetration {1000 * pen:.2f} mm, F/p {force / pen:.1f} N/m")
    assert force / pen == pytest.approx(k_c, rel=0.01)
    assert force == pytest.approx(150 * k_c / (150 + k_c) * cfg.task.penetration, rel=0.01)


def test_contact_numbers_converge_with_the_time_step(nominal):
    """Half the physics step changes the contact-loss time, the number of losses and the
    pitch-rate RMS of a chattering controller by <= 20 % (or 1 % of the slide)."""
    cfg = nominal.replace(task=dict(duration_s=9.0))
    wall = flat_wall(0.1)
    full, _ = _metrics(ConstantPolicy(0.0, 1.0), wall, cfg)
    half, _ = _metrics(ConstantPolicy(0.0, 1.0), wall, cfg.replace(task=dict(duration_s=9.0, physics_dt=cfg.task.physics_dt / 2)))
    slide = cfg.task.duration_s - cfg.task.slide_start_s
    print({k: (full[k], half[k]) for k in ("contact_loss_s", "contact_losses", "pitch_rate_rms_dps")})
    assert full["contact_losses"] > 10
    for k, floor in (("contact_loss_s", 0.01 * slide), ("contact_losses", 0.0), ("pitch_rate_rms_dps", 0.0)):
        assert abs(full[k] - half[k]) <= max(0.2 * abs(full[k]), floor), k


def test_chattering_constant_counts_losses_and_mid_gains_hold_contact(nominal):
    cfg = nominal.replace(task=dict(duration_s=9.0))
    chatter, tab = _metrics(ConstantPolicy(0.0, 1.0), flat_wall(0.1), cfg)
    hold, tab_hold = _metrics(ConstantPolicy(0.5, 0.5), flat_wall(0.1), cfg)
    print(f"constant 0,1: {chatter['contact_losses']} losses, {chatter['contact_loss_s']:.2f} s; "
          f"constant 0.5,0.5: {hold['contact_losses']} losses, CV {hold['normal_force_cv']:.3f}")
    assert chatter["contact_losses"] > 10 and chatter["contact_loss_s"] > 0.3
    # the geometric 1 mm gap misses most of it: the hops are about a millimetre
    assert chatter["out_of_contact_s"] < chatter["contact_loss_s"]
    assert hold["contact_losses"] == 0 and hold["contact_loss_s"] == 0.0
    assert hold["normal_force_cv"] <= 0.10
    # the true contact force equals the F/T's contact-frame normal force while it holds
    sliding = tab_hold[tab_hold["time"] > cfg.task.slide_start_s + 1.0]
    assert sliding["contact_force_n"].mean() == pytest.approx(sliding["force_normal"].mean(), rel=0.01)


def test_contact_metrics_on_a_hand_built_table():
    dt = 0.01
    t = np.arange(12) * dt
    force = np.array([0.0, 0.0, 3.0, 0.1, 0.2, 3.0, 3.0, 0.0, 1.0, 2.0, 0.19, 0.3])
    rate = np.array([0, 0, 0, 0, 10, -10, 10, -10, 10, -10, 10, -10], dtype=float)
    table = pd.DataFrame({"time": t, "position_error_m": 0.0, "lateral_error_m": 0.0, "gap_m": 0.0,
                          "friction_true": 0.2, "pitch_deg": 0.0, "pitch_rate_dps": rate,
                          "contact_force_n": force, "reward": -1.0})
    steps = {"attitude_error": np.zeros((12, 3)), "gains": np.zeros((12, 2))}
    m = episode_metrics(table, steps, False, slide_start_s=0.04, contact_start_s=0.0, dt=dt)
    # sliding from t = 0.04: forces 0.2 | 3 3 | 0 | 1 2 | 0.19 | 0.3 -> lost at 0.04, 0.07, 0.10
    assert m["contact_loss_s"] == pytest.approx(3 * dt)
    assert m["contact_losses"] == 3
    assert m["pitch_rate_rms_dps"] == pytest.approx(10.0)
    slide = force[4:]
    assert m["normal_force_mean_n"] == pytest.approx(slide.mean())
    assert m["normal_force_cv"] == pytest.approx(slide.std() / slide.mean())
    assert CONTACT_FLOOR_N == 0.2
    assert count_intervals(np.array([1, 1, 0, 1, 0, 0, 1], bool)) == 3 and count_intervals(np.zeros(4, bool)) == 0
    np.testing.assert_array_equal(lost_contact([0.1, 0.1, 5], [False, True, True]), [False, True, False])


def test_constant_gains_pay_no_smoothness_cost_not_even_at_the_first_step(nominal):
    """The action term prices a change between consecutive actions; the first action has no
    predecessor, so a constant controller's r_action is exactly 0 (it used to pay up to l_a once
    for differing from the 0.5/0.5 initial value, a wall-independent offset in every return)."""
    cfg = nominal.replace(task=dict(duration_s=2.0))
    for gains in [(0.0, 0.5), (0.0, 0.0), (1.0, 0.2)]:
        (r,) = run_batch([flat_wall(0.3)], [0], ConstantPolicy(*gains), cfg)
        assert np.abs(r.steps["r_action"]).max() == 0.0, gains
    # a switch is still priced: (0, 1) -> (1, 0) turns the unit direction by sqrt(2)
    class Switch:
        name = "switch"
        k = 0

        def act(self, obs):
            self.k += 1
            return np.array([[0.0, 1.0] if self.k < 10 else [1.0, 0.0]])
    (r,) = run_batch([flat_wall(0.3)], [0], Switch(), cfg)
    assert r.steps["r_action"][9] == pytest.approx(-cfg.reward.action * 2.0, rel=1e-5)
    assert np.abs(np.delete(r.steps["r_action"], 9)).max() == 0.0
