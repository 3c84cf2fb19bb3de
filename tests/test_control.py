import dataclasses
import math

import numpy as np
import pytest

from vicdata.config import ControllerConfig
from vicdata.control import actuator, gains, impedance, rotations
from vicdata.policies import HandcraftedTeacher, PolicyError
from vicdata.policies.factory import parse_policy


def test_delay_line_returns_command_from_d_steps_ago_exactly():
    rng = np.random.default_rng(0)
    delays = np.array([0, 2, 3])
    line = actuator.DelayLine(delays)
    cmds = rng.normal(size=(20, 3, 6))
    out = np.stack([line.push(c) for c in cmds])
    for b, d in enumerate(delays):
        np.testing.assert_array_equal(out[d:, b], cmds[:20 - d, b])
        np.testing.assert_array_equal(out[:d, b], 0.0)       # initial history: zero feedback (hover)


def test_saturation_clips_force_and_torque_axes_to_their_limits():
    w = np.array([[40.0, -31.0, 5.0, 6.0, -0.5, -7.0]])
    limits = np.array([[30.0] * 3 + [5.0] * 3])
    np.testing.assert_array_equal(actuator.saturate(w, limits), [[30.0, -30.0, 5.0, 5.0, -0.5, -5.0]])


def test_gain_filter_respects_bounds_and_slew_rate():
    """Random commands (NaN included) move each gain by at most the slew limit per period and keep
    it in [0, 1] and the physical gains in their ranges. Fails if the filter's clip, NaN guard or
    slew limit break (its first-order response: the next test)."""
    cfg = ControllerConfig()
    dt = 0.01
    rng = np.random.default_rng(1)
    g = np.full((4, 2), 0.5)
    for _ in range(500):
        cmd = rng.uniform(-0.5, 1.5, size=(4, 2))
        cmd[0, 0] = np.nan
        new = gains.filter_gains(g, cmd, cfg, dt)
        assert np.all(np.abs(new - g) <= cfg.gain_slew_per_s * dt + 1e-12)
        assert np.all((new >= 0) & (new <= 1))
        k = impedance.physical_gains(new, cfg)
        assert np.all((k[:, 0] >= cfg.k_l_range[0]) & (k[:, 0] <= cfg.k_l_range[1]))
        assert np.all((k[:, 1] >= cfg.k_a_range[0]) & (k[:, 1] <= cfg.k_a_range[1]))
        g = new

def test_gain_filter_step_response_is_the_first_order_lag_at_its_cutoff():
    """With the slew limit out of the way, a unit step of the command is followed as the
    continuous lag tau y' = u - y, tau = 1 / (2 pi f_c), sampled every dt (the step held from
    the sample it is commanded at): 1 - e^-1 of it is reached one tau after the step, within a
    sample, and the whole response is 1 - exp(-t / tau). Fails if the filter's coefficient, its
    cutoff (Hz vs rad/s) or its time base is wrong, or the slew limit acts when it should not."""
    dt = 0.01
    fast = ControllerConfig(gain_slew_per_s=1e9)
    tau = 1.0 / (2 * math.pi * fast.gain_cutoff_hz)
    y, out = np.zeros((1, 2)), []
    for _ in range(100):
        y = gains.filter_gains(y, np.ones((1, 2)), fast, dt)
        out.append(y[0, 0])
    t = dt * np.arange(1, 101)                                  # time since the step of each output
    reached = t[np.argmax(np.array(out) >= 1 - math.exp(-1))]
    assert abs(reached - tau) <= dt
    np.testing.assert_allclose(out, 1 - np.exp(-t / tau), rtol=0, atol=1e-12)
    # with the slew limit on, the same step ramps at the slew rate first
    slow = gains.filter_gains(np.zeros((1, 2)), np.ones((1, 2)), ControllerConfig(), dt)
    assert slow[0, 0] == pytest.approx(ControllerConfig().gain_slew_per_s * dt)


def test_impedance_law_matches_hand_computation():
    cfg = ControllerConfig()
    pi = np.array([[0.25, 0.75]])
    k_l = 20 + 130 * 0.25
    k_a = 10 + 14 * 0.75
    m, inertia = np.array([4.5]), np.array([[0.07, 0.045, 0.105]])
    pos_err, vel_err = np.array([[0.01, -0.02, 0.03]]), np.array([[0.1, 0.0, -0.1]])
    att_err, omega = np.array([[0.0, 0.05, 0.0]]), np.array([[0.0, 0.2, 0.0]])
    w = impedance.impedance_wrench(pi, pos_err, vel_err, np.zeros((1, 3)), att_err, omega, m, inertia, cfg)
    z = cfg.zeta
    assert w[0, 0] == pytest.approx(-2 * z * math.sqrt(k_l * 4.5) * 0.1 - k_l * 0.01)
    assert w[0, 2] == pytest.approx(-2 * z * math.sqrt(150 * 4.5) * -0.1 - 150 * 0.03)
    assert w[0, 4] == pytest.approx(-2 * z * math.sqrt(k_a * 0.045) * 0.2 - k_a * 0.05)
    # damping normalised by inertia: each axis has damping ratio zeta
    for k, mm in ((k_l, 4.5), (k_a, 0.045)):
        d = impedance.damping(np.array(k), np.array(mm), z)
        assert d / (2 * math.sqrt(k * mm)) == pytest.approx(z)


def test_rotation_helpers_agree():
    rng = np.random.default_rng(2)
    rpy = rng.uniform(-0.7, 0.7, size=(10, 3))
    q = rotations.euler_to_quat(rpy)
    R = rotations.quat_to_mat(q)
    np.testing.assert_allclose(np.einsum("bij,bkj->bik", R, R), np.tile(np.eye(3), (10, 1, 1)), atol=1e-12)
    np.testing.assert_allclose(rotations.mat_to_euler(R), rpy, atol=1e-12)
    v = rotations.quat_to_rotvec(q)
    angle = np.linalg.norm(v, axis=1)
    np.testing.assert_allclose(np.cos(angle), 0.5 * (np.trace(R, axis1=1, axis2=2) - 1), atol=1e-12)


def test_teacher_onset_floor_and_step_hold():
    """The slide's breakaway lifts the flat floor to 2 N inside [-1, 1.5) s of the slide start; a
    passed step keeps the step floor for step_hold_s; both end exactly when stated."""
    t = HandcraftedTeacher(slew=0.0)                # the defaults: 1.55 N flat, 2 N onset, 0.5 s hold
    flat, step = [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.01, 0.01]
    def obs(time, heights):
        return {"privileged_friction": np.array([[0.3]]), "privileged_heights": np.array([heights]),
                "privileged_gap": np.array([[0.0]]), "time": np.array([[time]])}
    f155, f2 = t.contact_floor(1.55), t.contact_floor(2.0)
    assert f155 == pytest.approx((1550 / 68.45 - 20) / 130, rel=1e-9)
    s0 = t.slide_start_s
    for time, want in [(s0 - 1.5, f155), (s0 - 1.0, f2), (s0, f2), (s0 + 1.49, f2), (s0 + 1.5, f155), (s0 + 3, f155)]:
        assert HandcraftedTeacher(slew=0.0).act(obs(time, flat))[0, 0] == pytest.approx(want, abs=1e-12), time
    # a step at t = 8 s, then flat ground: the step floor (2 N) holds for 0.5 s, then 1.55 N
    t = HandcraftedTeacher(slew=0.0)
    assert t.act(obs(8.0, step))[0, 0] == pytest.approx(t.contact_floor(t.hold_force_step_n))
    got = [t.act(obs(8.0 + 0.01 * k, flat))[0, 0] for k in range(1, 60)]
    np.testing.assert_allclose(got[:49], t.contact_floor(2.0), atol=1e-12)     # 8.01 .. 8.49 s
    np.testing.assert_allclose(got[50:], f155, atol=1e-12)                     # 8.51 s on
    # a new episode (time goes back) forgets the step
    assert t.act(obs(8.2, flat))[0, 0] == pytest.approx(f155)
    # off the wall the free-flight gains win over the hold
    t.act(obs(9.0, step))
    free = {**obs(9.1, flat), "privileged_gap": np.array([[0.05]])}
    assert t.act(free)[0, 0] == pytest.approx(t.k_l_free)


def test_teacher_rule():
    t = HandcraftedTeacher(mu_knots=(0.1, 0.4, 0.7), k_l_knots=(0.3, 0.1, 0.0), k_a_knots=(0.4, 0.5, 0.8), k_a_flat_knots=(0.4, 0.5, 0.8),
                           k_l_rough=0.2, rough_scale=0.004, k_l_free=0.6, k_a_free=0.45, contact_gap=0.002,
                           k_l_recede=0.5, recede=0.005, recede_points=4, step_rise=0.006, k_a_step=0.7, hold_force_n=0.0,
                           hold_force_rough_n=0.0, hold_force_step_n=0.0, slew=0.0)
    flat = [0.0, 0.0, 0.0, 0.0]
    obs = {"privileged_friction": np.array([[0.05], [0.25], [0.55], [0.9], [0.25], [0.25], [0.25], [0.25]]),
           "privileged_heights": np.array([flat, flat, flat, flat, [0, 0.001, -0.001, 0.0],
                                           [0, 0, -0.002, -0.008], [0, 0, 0.01, 0.01], flat]),
           "privileged_gap": np.array([[0.0]] * 7 + [[0.01]]),
           "time": np.zeros((8, 1))}
    a = t.act(obs)
    np.testing.assert_allclose(a[0], [0.3, 0.4])                   # below the first knot: its gains
    np.testing.assert_allclose(a[1], [0.2, 0.45])                  # halfway between knots 1 and 2
    np.testing.assert_allclose(a[2], [0.05, 0.65])                 # halfway between knots 2 and 3
    np.testing.assert_allclose(a[3], [0.0, 0.8])                   # high friction: soft normal, stiff pitch
    np.testing.assert_allclose(a[4], [0.2 + 0.2 * 0.5, 0.45])     # uneven ahead (2 mm range): stiffer normal
    np.testing.assert_allclose(a[5], [0.5, 0.45])                  # surface falls away 8 mm: follow it
    np.testing.assert_allclose(a[6], [0.0, 0.7])                   # step ahead: compliant normal
    np.testing.assert_allclose(a[7], [0.6, 0.45])                  # off the wall: free-flight gains
    # the contact floor: k_l whose steady force, in series with the tip's 1000 N/m, is 3 N:
    # k = 3 * 1000 / (0.07 * 1000 - 3) = 44.78 N/m -> (44.78 - 20) / 130 = 0.1906
    held = dataclasses.replace(t, hold_force_n=3.0, hold_force_rough_n=3.0, hold_force_step_n=3.0)
    assert held.contact_floor() == pytest.approx((3000 / 67 - 20) / 130, rel=1e-9)
    b = held.act(obs)
    f = held.contact_floor()
    #       schedule above the floor | lifted to it | uneven: floor... + 0.1 | recede | step: floor | free
    np.testing.assert_allclose(b[:, 0], [0.3, 0.2, f, f, 0.2 + 0.1, 0.5, f, 0.6], atol=1e-12)
    assert b[3, 1] == pytest.approx(0.8) and b[6, 1] == pytest.approx(0.7)   # k_a unchanged by the floor
    k_l_phys = 20 + 130 * held.contact_floor()
    assert k_l_phys * 1000 / (k_l_phys + 1000) * 0.07 == pytest.approx(3.0, rel=1e-9)
    # three floors: flat ground ahead, uneven ground ahead, a step being passed
    three = dataclasses.replace(t, k_l_knots=(0.0, 0.0, 0.0), hold_force_n=2.0, hold_force_rough_n=3.0,
                                hold_force_step_n=2.5)
    c = three.act(obs)
    f2, f3, f25 = (three.contact_floor(x) for x in (2.0, 3.0, 2.5))
    assert f2 == pytest.approx((2000 / 68 - 20) / 130, rel=1e-9)
    np.testing.assert_allclose(c[:7, 0], [f2, f2, f2, f2, f3 + 0.1, 0.5, f25], atol=1e-12)
    # a steady 5 deg slope is no step (8.7 mm over 10 cm, spread over the look-ahead), a 9 mm jump is
    slope = {**obs, "privileged_heights": np.array([[0, 0.00175, 0.0044, 0.0087], [0, 0.0, 0.0, 0.009]]),
             "privileged_friction": np.full((2, 1), 0.25), "privileged_gap": np.zeros((2, 1)),
             "time": np.zeros((2, 1))}
    d = three.act(slope)
    assert d[0, 1] == pytest.approx(0.45) and d[1, 1] == pytest.approx(0.7)
    # recede_points limits how far ahead a fall counts: a 4 mm fall at 5 cm stiffens the
    # normal with 3 points, the same fall only at 10 cm does not
    fall = {"privileged_friction": np.full((2, 1), 0.25), "privileged_gap": np.zeros((2, 1)),
            "privileged_heights": np.array([[0, -0.001, -0.004, -0.004], [0, 0, 0, -0.004]]),
            "time": np.zeros((2, 1))}
    e = HandcraftedTeacher(slew=0.0, k_l_recede=0.8, recede=0.003, recede_points=3).act(fall)
    assert e[0, 0] == pytest.approx(0.8) and e[1, 0] < 0.5



def test_teacher_flat_floor_per_friction_and_flat_vs_uneven_pitch_knots():
    # a floor per friction knot (2.0 / 2.0 / 1.6 N at mu 0.1 / 0.4 / 0.7) and k_a
    # following k_a_flat_knots (0.5, 0.8, 1.0) on flat ground; on uneven ground the 2.7 N floor
    # and k_a_knots
    t = HandcraftedTeacher(slew=0.0, hold_force_n=(2.0, 2.0, 1.6))
    mu = np.array([[0.05], [0.4], [0.55], [0.7], [0.9], [0.55]])
    rough = [0.0, 0.001, 0.0, 0.001]                      # 1 mm range: uneven, no step, no fall
    obs = {"privileged_friction": mu, "privileged_gap": np.zeros((6, 1)), "time": np.zeros((6, 1)),
           "privileged_heights": np.array([[0.0] * 4] * 5 + [rough])}
    a = t.act(obs)
    def floor(f):                                         # k = F k_c / (delta k_c - F), normalised
        return (f * 1000 / (0.07 * 1000 - f) - 20) / 130
    np.testing.assert_allclose(a[:5, 0], [floor(2.0), floor(2.0), floor(1.8), floor(1.6), floor(1.6)], atol=1e-12)
    np.testing.assert_allclose(a[:5, 1], [0.5, 0.8, 0.9, 1.0, 1.0], atol=1e-12)
    assert a[5, 0] == pytest.approx(min(floor(2.7) + 0.11 * 0.001 / 0.0047, 1.0))
    assert a[5, 1] == pytest.approx(0.85)                 # halfway between k_a_knots 0.7 and 1.0
    # the floor force decides the steady normal force: k_l (in series with the tip) * delta
    k = 20 + 130 * a[3, 0]
    assert k * 1000 / (k + 1000) * 0.07 == pytest.approx(1.6, rel=1e-9)
    # one number is one floor at every friction (the default: 1.55 N)
    one = dataclasses.replace(t, hold_force_n=2.0).act(obs)
    np.testing.assert_allclose(one[:5, 0], floor(2.0), atol=1e-12)
    np.testing.assert_allclose(HandcraftedTeacher(slew=0.0).act(obs)[:5, 0], floor(1.55), atol=1e-12)
    # the rough floor per friction knot too (7 / 5.5 / 4 N): uneven ground at mu 0.05 / 0.25 /
    # 0.55 / 0.9 gets 7, 6.25, 4.75 and 4 N (plus the rough term); flat ground keeps its own floor
    knots = dataclasses.replace(t, hold_force_rough_n=(7.0, 5.5, 4.0))
    mu4 = np.array([[0.05], [0.25], [0.55], [0.9], [0.25]])
    uneven = {"privileged_friction": mu4, "privileged_gap": np.zeros((5, 1)), "time": np.zeros((5, 1)),
              "privileged_heights": np.array([rough] * 4 + [[0.0] * 4])}
    r = knots.act(uneven)[:, 0]
    bump = 0.11 * 0.001 / 0.0047
    np.testing.assert_allclose(r[:4], [floor(7.0) + bump, floor(6.25) + bump, floor(4.75) + bump, floor(4.0) + bump],
                               atol=1e-12)
    assert r[4] == pytest.approx(floor(2.0))

def test_teacher_slew_spreads_a_switch_and_restarts_with_each_episode():
    t = HandcraftedTeacher(slew=0.02)
    def obs(time, gap):
        return {"privileged_friction": np.full((1, 1), 0.7), "privileged_heights": np.zeros((1, 4)),
                "privileged_gap": np.full((1, 1), gap), "time": np.full((1, 1), time)}
    free = t.rule(obs(0.0, 0.05))
    contact = t.rule(obs(0.0, 0.0))
    np.testing.assert_allclose(t.act(obs(0.0, 0.05)), free)          # first period: the rule itself
    out = [t.act(obs(0.01 * k, 0.0)) for k in range(1, 40)]           # contact from the second on
    steps = np.abs(np.diff(np.concatenate([free, *out]), axis=0))
    assert steps.max() <= 0.02 + 1e-12
    np.testing.assert_allclose(out[0], free + np.clip(contact - free, -0.02, 0.02))
    np.testing.assert_allclose(out[-1], contact)                      # arrived (|change| < 0.02 * 39)
    np.testing.assert_allclose(t.act(obs(0.39, 0.0)), out[-1])          # same period twice: same answer
    np.testing.assert_allclose(t.act(obs(0.0, 0.05)), free)           # time went back: a new episode
    np.testing.assert_allclose(HandcraftedTeacher(slew=0.0).act(obs(0.5, 0.0)), contact)


@pytest.mark.parametrize("text", ["constant:0.5", "constant:a,b", "constant:1.5,0.5", "constant:0.5,-1",
                                  "teach", "constant:nan,0.5"])
def test_invalid_policy_strings(text):
    with pytest.raises(PolicyError) as err:
        parse_policy(text)
    assert text.split(":")[0] in str(err.value) or "KL" in str(err.value)
    assert "\n" not in str(err.value)


def test_constant_policy_is_batched():
    p = parse_policy("constant:0.2,0.9")
    np.testing.assert_array_equal(p.act({"time": np.zeros((3, 1))}), [[0.2, 0.9]] * 3)


def test_torch_module_adapter_runs_in_closed_loop_shape_checked():
    import torch

    from vicdata.policies import TorchPolicy

    torch.manual_seed(0)
    net = torch.nn.Sequential(torch.nn.Linear(3, 2), torch.nn.Sigmoid())
    policy = TorchPolicy(net, lambda obs: obs["attitude_error"], name="tiny")
    obs = {"attitude_error": np.array([[0.0, 0.1, 0.0], [0.0, -0.2, 0.0]]), "time": np.zeros((2, 1))}
    a = policy.act(obs)
    expected = net(torch.tensor(obs["attitude_error"], dtype=torch.float32)).detach().numpy()
    np.testing.assert_allclose(a, expected, rtol=1e-6)
    wrong = TorchPolicy(torch.nn.Linear(3, 3), lambda o: o["attitude_error"], name="wrong")
    with pytest.raises(PolicyError, match=r"wrong: module returned shape \(2, 3\), expected \(B, 2\)"):
        wrong.act(obs)


def test_rotvec_of_q_and_minus_q_agree_and_small_angles_are_exact():
    rng = np.random.default_rng(3)
    q = rng.normal(size=(20, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    np.testing.assert_allclose(rotations.quat_to_rotvec(q), rotations.quat_to_rotvec(-q), atol=1e-12)
    tiny = rotations.euler_to_quat(np.array([[0.0, 1e-9, 0.0], [0.0, 0.0, 0.0]]))
    np.testing.assert_allclose(rotations.quat_to_rotvec(tiny), [[0, 1e-9, 0], [0, 0, 0]], atol=1e-18)


def test_reward_terms_match_the_formula_term_by_term():
    from vicdata.config import RewardConfig
    from vicdata.control.reward import reward_terms

    w = RewardConfig(attitude=2.0, position=3.0, distance=5.0, rate=7.0, action=11.0)
    e_r, e_p = np.array([[0.1, -0.2, 0.05]]), np.array([[0.03, -0.04]])
    gap, omega = np.array([0.002]), np.array([[0.5, 0.0, -1.0]])
    a, a_prev = np.array([[0.6, 0.8]]), np.array([[1.0, 0.0]])
    t = reward_terms(e_r, e_p, gap, omega, a, a_prev, w)
    assert t["r_attitude"][0] == pytest.approx(-2.0 * (0.01 + 0.04 + 0.0025))
    assert t["r_position"][0] == pytest.approx(-3.0 * (0.0009 + 0.0016))
    assert t["r_distance"][0] == pytest.approx(-5.0 * 0.002 ** 2)
    assert t["r_rate"][0] == pytest.approx(-7.0 * 1.25)
    # unit vectors (0.6, 0.8) and (1, 0): |diff|^2 = 0.4^2 + 0.8^2 = 0.8
    assert t["r_action"][0] == pytest.approx(-11.0 * 0.8, rel=1e-5)
    assert t["reward"][0] == pytest.approx(sum(t[k][0] for k in ("r_attitude", "r_position", "r_distance",
                                                                "r_rate", "r_action")))
    # penetration is not penalised by d: only a gap is
    assert reward_terms(e_r, e_p, np.array([-0.01]), omega, a, a, w)["r_distance"][0] == 0.0
    # lost contact: l_c ((F_min - F) / F_min)^2 below the floor, 0 above it and where not commanded
    wc = RewardConfig(contact=4.0, contact_floor_n=2.0)
    f = np.array([0.0, 0.5, 2.0, 5.0, np.nan])
    many = lambda x: np.repeat(x, 5, axis=0)  # noqa: E731
    tc = reward_terms(many(e_r), many(e_p), np.zeros(5), many(omega), many(a), many(a_prev), wc, contact_force=f)
    np.testing.assert_allclose(tc["r_contact"], [-4.0, -4.0 * 0.75 ** 2, 0.0, 0.0, 0.0])
    np.testing.assert_allclose(tc["reward"], sum(tc[k] for k in tc if k != "reward"))
    assert (reward_terms(e_r, e_p, gap, omega, a, a_prev, wc)["r_contact"] == 0).all()   # no force given


def test_the_reactive_teacher_is_the_teacher_on_flat_ground_ahead_whatever_the_ground():
    """``teacher:reactive`` reads no ground ahead: on any heights it asks for exactly what the
    full teacher asks for on flat ground at the same friction, gap and time; the full teacher
    differs from it where the ground recedes, steps or is uneven."""
    from vicdata.policies.factory import parse_policy

    rng = np.random.default_rng(4)
    n = 400
    obs = {"privileged_friction": rng.uniform(0.03, 0.95, (n, 1)),
           "privileged_heights": np.concatenate([np.zeros((n, 1)), rng.normal(0, 0.006, (n, 3))], axis=1),
           "privileged_gap": np.where(rng.random((n, 1)) < 0.1, 0.05, 0.0),
           "time": np.full((n, 1), 4.0)}
    reactive, full = parse_policy("teacher:reactive"), HandcraftedTeacher()
    assert reactive.name == "teacher:reactive"
    flat = {**obs, "privileged_heights": np.zeros((n, 4))}
    held = np.ones(n, dtype=bool)                  # even a step hold does not reach it: no step is seen
    np.testing.assert_array_equal(reactive.rule(obs, after_step=~held), full.rule(flat, after_step=~held))
    np.testing.assert_array_equal(reactive.step_ahead(obs), np.zeros(n, dtype=bool))
    differs = np.abs(full.rule(obs) - reactive.rule(obs)).max(axis=1) > 1e-9
    assert differs.mean() > 0.5                    # the look-ahead matters on most of these grounds


def test_a_teacher_spec_changes_exactly_the_parameters_it_names():
    """``teacher:KEY=VALUE/...`` is the default teacher with those fields replaced, of each field's
    kind, and named by its spec; a wrong key, kind or count is refused in one line naming it."""
    from vicdata.errors import VicdataError

    t = parse_policy("teacher:k_a_step=0.3/mu_knots=0.1,0.3,0.6/recede_points=4/hold_force_n=2")
    base = HandcraftedTeacher()
    changed = {k for k, v in t.params().items() if v != base.params()[k]}
    assert changed == {"k_a_step", "mu_knots", "recede_points", "hold_force_n", "name"}
    assert (t.k_a_step, t.mu_knots, t.recede_points, t.hold_force_n) == (0.3, (0.1, 0.3, 0.6), 4, 2.0)
    assert isinstance(t.recede_points, int) and t.name == "teacher:k_a_step=0.3/mu_knots=0.1,0.3,0.6/recede_points=4/hold_force_n=2"
    for spec, words in [("k_a_stp=0.3", "KEY one of"), ("k_a_step=x", "expected a number"),
                        ("mu_knots=0.1,0.2", "expected 3 comma-separated numbers, got 2"),
                        ("recede_points=1.5", "whole number"), ("k_a_step=nan", "finite"),
                        ("k_a_step=0.1/k_a_step=0.2", "given twice"), ("k_a_step", "KEY=VALUE"),
                        ("name=x", "KEY one of")]:
        with pytest.raises(VicdataError, match=words) as err:
            parse_policy(f"teacher:{spec}")
        assert "\n" not in str(err.value) and f"teacher:{spec}" in str(err.value)
