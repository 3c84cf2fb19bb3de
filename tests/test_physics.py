"""Physics acceptance: free flight, the stability bound, contact statics, sliding friction,
tilt vs friction, the teacher on eval-3patch and a sharp 2 cm step.

The bounds are analytic or derived from the physics, not fitted to a run: each loop is the PD
law ``m e'' = -(d e' + k e)(t - tau)``, d = 2 zeta sqrt(k m), through the actuator delay plus
half a control period (the zero-order hold; the controller reads the state at the period's
end), whose dominant mode and stability bound are computed below; statics are moment and
force balances."""
import cmath
import math

import numpy as np
import pytest
from conftest import flat_wall

from vicdata.config import SimConfig
from vicdata.control import impedance
from vicdata.policies import ConstantPolicy, HandcraftedTeacher
from vicdata.sim.batched import run_batch
from vicdata.sim.table import step_table
from vicdata.surfaces import load_surfaces, parse_surfaces


def run(policy, surfaces, seeds, cfg):
    results = run_batch(surfaces, seeds, policy, cfg)
    return results, [step_table(r.steps, cfg) for r in results]


def loop_delay(cfg: SimConfig) -> float:
    """The feedback delay of every loop: the actuator's, plus half a control period (zero-order hold)."""
    return cfg.actuator.delay_s + 0.5 * cfg.task.control_dt


def delayed_mode(k: float, inertia: float, zeta: float, tau: float) -> complex:
    """The dominant root s of inertia s^2 + (d s + k) e^(-s tau) = 0, d = 2 zeta sqrt(k inertia):
    Newton's method followed from tau = 0 (the undelayed pair) in small steps of tau."""
    d, wn = 2 * zeta * math.sqrt(k * inertia), math.sqrt(k / inertia)
    s = complex(-zeta * wn, wn * math.sqrt(1 - zeta ** 2))
    for h in np.linspace(0.0, tau, 1001)[1:]:
        for _ in range(20):
            e = cmath.exp(-s * h)
            s -= (inertia * s * s + (d * s + k) * e) / (2 * inertia * s + d * e - h * (d * s + k) * e)
    assert abs(inertia * s * s + (d * s + k) * cmath.exp(-s * tau)) < 1e-9 * k
    return s


def envelope(s: complex, t: float) -> float:
    """Bound on |e(t)| / |e(0)| of a mode s released at rest: e^(Re s t) / sqrt(1 - zeta_s^2)."""
    zeta_s = -s.real / abs(s)
    return math.exp(s.real * t) / math.sqrt(1 - zeta_s ** 2)


def critical_stiffness(inertia: float, zeta: float, tau: float) -> float:
    """The stiffness at which the delayed PD loop loses stability: at the crossover
    x = omega / omega_n solves x^4 = 1 + 4 zeta^2 x^2, and omega tau uses up the phase margin
    atan(2 zeta x)."""
    x = math.sqrt(2 * zeta ** 2 + math.sqrt(4 * zeta ** 4 + 1))
    return inertia * (math.atan(2 * zeta * x) / (x * tau)) ** 2


def test_free_flight_settles_from_5cm_5deg_at_mid_gains(nominal):
    """Each axis decays at least as fast as the slowest mode of its delayed PD loop; fails if the
    damping law, the mid gains, the delay or the integration slow the settling down."""
    cfg = nominal.replace(task=dict(duration_s=4.0, hover_s=10.0, init_position_offset=(0.03, 0.03, 0.03),
                                    init_attitude_offset_deg=(3.0, 3.0, 3.0)))
    (r,), _ = run(ConstantPolicy(0.5, 0.5), [flat_wall(0.3)], [0], cfg)
    t = r.steps["time"][:, 0]
    pos = np.linalg.norm(r.steps["position_error"], axis=1)
    att = np.rad2deg(np.linalg.norm(r.steps["attitude_error"], axis=1))
    assert pos[0] == pytest.approx(0.052, abs=0.001) and att[0] == pytest.approx(5.2, abs=0.1)
    ctl, veh, tau = cfg.controller, cfg.vehicle, loop_delay(cfg)
    k_lin = impedance.stiffness(np.full((1, 2), 0.5), ctl)[0][0]
    k_ang = impedance.stiffness(np.full((1, 2), 0.5), ctl)[1][0]
    slow_lin = max(envelope(delayed_mode(k, veh.mass, ctl.zeta, tau), 3.0) for k in k_lin)
    slow_ang = max(envelope(delayed_mode(k, j, ctl.zeta, tau), 3.0) for k, j in zip(k_ang, veh.inertia))
    late = t >= 3.0
    print(f"after 3 s: position error {pos[late].max():.2e} m (bound {pos[0] * slow_lin:.2e}), attitude "
          f"{att[late].max():.3f} deg (bound {att[0] * slow_ang:.3f})")
    assert pos[late].max() <= pos[0] * slow_lin and att[late].max() <= att[0] * slow_ang


def _late_pitch_amplitude(cfg):
    _, (tab,) = run(ConstantPolicy(1.0, 1.0), [flat_wall(0.3)], [0], cfg)
    return float(tab["pitch_deg"][tab["time"] > 3.0].abs().max())


def _free_flight_pitch(k_a_max: float | None = None, delay_s: float | None = None) -> SimConfig:
    """Free flight at k_a max from a 5 deg pitch offset (the gains' top: ConstantPolicy(1, 1))."""
    cfg = SimConfig().replace(randomisation=dict(enabled=False),
                              task=dict(duration_s=5.0, hover_s=10.0, init_attitude_offset_deg=(0.0, 5.0, 0.0)))
    if k_a_max is not None:
        cfg = cfg.replace(controller=dict(k_a_range=(cfg.controller.k_a_range[0], k_a_max)))
    return cfg.replace(actuator=dict(delay_s=delay_s)) if delay_s is not None else cfg


@pytest.fixture(scope="module")
def limit_cycle() -> float:
    """The free-flight pitch limit cycle of k_a max (24, past the delay bound) [deg]: what the
    friction of a contact has to damp."""
    return _late_pitch_amplitude(_free_flight_pitch())


def test_stability_bound_on_pitch_stiffness_and_delay(limit_cycle):
    """The pitch loop is stable below the delayed PD loop's critical stiffness (18.8 N m/rad at
    30 ms + half a period) and grows past it: k_a 16 decays within its mode's envelope, k_a 24
    (the range's top, past the bound on purpose) and k_a 16 through 50 ms (bound 7.6) grow beyond
    the 5 deg offset until the torque limit holds them. Fails if the delay line, the damping law
    or the pitch inertia change the loop."""
    cfg = _free_flight_pitch()
    inertia, zeta, tau = cfg.vehicle.inertia[1], cfg.controller.zeta, loop_delay(cfg)
    k_crit = critical_stiffness(inertia, zeta, tau)
    k_crit_slow = critical_stiffness(inertia, zeta, tau + 0.02)
    assert 16.0 < k_crit < cfg.controller.k_a_range[1] and k_crit_slow < 16.0
    stable = _late_pitch_amplitude(_free_flight_pitch(16.0))
    too_slow = _late_pitch_amplitude(_free_flight_pitch(16.0, delay_s=0.05))
    decay = envelope(delayed_mode(16.0, inertia, zeta, tau), 3.0)
    print(f"critical k_a {k_crit:.1f} (50 ms: {k_crit_slow:.1f}); late pitch amplitude in free flight: k_a 16 "
          f"{stable:.3f} deg (bound {5 * decay:.3f}), k_a max 24 {limit_cycle:.2f} deg, k_a 16 with 50 ms delay {too_slow:.2f} deg")
    assert delayed_mode(cfg.controller.k_a_range[1], inertia, zeta, tau).real > 0
    assert stable <= 5.0 * decay
    assert limit_cycle > 5.0 and too_slow > 5.0


def test_friction_damps_the_stiffest_pitch_gain_in_contact(nominal, limit_cycle):
    """k_a max limit-cycles in free flight (above) but not while sliding on a high-friction wall:
    the friction of the contact damps the pitch loop, which is why the teacher raises k_a there.
    At mu 0.7 the pitch holds the static tilt of the moment balance (as in
    test_constant_gain_tilt_grows_with_friction) and what is left of the transient decays; at
    mu 0.05 (a friction moment of ~1 % of the torque limit) it cycles as in free flight, at
    least half the free-flight amplitude. Fails if the contact's friction stops damping the
    loop or if the low-friction loop stops cycling."""
    cfg = nominal.replace(task=dict(duration_s=9.0))
    _, (tab,) = run(ConstantPolicy(0.0, 1.0), [flat_wall(0.7)], [0], cfg)
    _, (low,) = run(ConstantPolicy(0.0, 1.0), [flat_wall(0.05)], [0], cfg)
    late = lambda t: t[t["time"] > 6.0]  # noqa: E731
    swing, swing_low = (float(late(t)["pitch_deg"].std()) for t in (tab, low))
    hi = late(tab)
    static = static_tilt_deg(cfg, cfg.controller.k_a_range[1], hi["force_normal"].mean(), 0.7)
    first, second = (float(hi["pitch_deg"][sel].std()) for sel in (hi["time"] < 7.5, hi["time"] >= 7.5))
    print(f"k_a max sliding: pitch {hi['pitch_deg'].mean():.3f} deg (static tilt {static:.3f}), std {swing:.3f} deg "
          f"({first:.3f} then {second:.3f}) at mu 0.7; std {swing_low:.2f} deg (amplitude {math.sqrt(2) * swing_low:.2f}) "
          f"at mu 0.05; free-flight limit cycle {limit_cycle:.2f} deg")
    assert hi["pitch_deg"].mean() == pytest.approx(static, rel=0.01) and second < first
    assert math.sqrt(2) * swing_low > 0.5 * limit_cycle
@pytest.mark.parametrize("pi_l", [0.0, 0.5, 1.0])
def test_steady_contact_normal_force_is_k_delta(nominal, pi_l):
    """A held press on a flat wall settles at the series-spring force k_l k_c / (k_l + k_c) delta
    to 1 %, the F/T sensor reads the true contact force and the tip sinks F / k_c into the wall.
    Fails if the impedance law, the tip's contact stiffness (its mapping to MuJoCo's solref) or
    the sensor's contact-frame projection change."""
    cfg = nominal.replace(task=dict(duration_s=8.0, settle_s=10.0))     # contact, no sliding
    (r,), (tab,) = run(ConstantPolicy(pi_l, 0.5), [flat_wall(0.4)], [0], cfg)
    k_l = cfg.controller.k_l_range[0] + pi_l * (cfg.controller.k_l_range[1] - cfg.controller.k_l_range[0])
    late = tab[tab["time"] > 6.5]         # the press ends at 3.1 s; k_l min settles in ~2.4 s
    fn = late["force_normal"].mean()
    # the controller's spring k_l in series with the tip's contact spring k_c: the tip sinks
    # F/k_c into the wall, so F = k_l (delta - F/k_c) = k_l k_c / (k_l + k_c) delta
    k_c = cfg.contact.stiffness
    expected = k_l * k_c / (k_l + k_c) * cfg.task.penetration
    print(f"k_l {k_l:.0f}: F_n {fn:.3f} N vs series k delta {expected:.3f} N (k_l delta {k_l * cfg.task.penetration:.3f})")
    assert fn == pytest.approx(expected, rel=0.01)
    assert late["contact_force_n"].mean() == pytest.approx(fn, rel=0.01)       # F/T == true contact
    assert -late["gap_m"].mean() == pytest.approx(fn / k_c, rel=0.02)          # penetration F / k_c
    assert tab["in_contact"][tab["time"] > 6.5].all()


@pytest.mark.parametrize("mu", [0.1, 0.4, 0.8])
def test_sliding_friction_ratio_and_quiet_normal_force(nominal, mu):
    """Coulomb's law |F_f| = mu F_n while sliding, and a steady normal force on a flat wall at
    constant gains, both to the contact law's tolerance (ContactConfig.impedance, 1 %); fails if
    the friction cone, the contact-frame projection or the contact's steadiness break."""
    cfg = nominal.replace(task=dict(duration_s=9.0))
    (r,), (tab,) = run(ConstantPolicy(0.5, 0.5), [flat_wall(mu)], [0], cfg)
    sliding = tab[tab["time"] > 5.0]
    ratio = sliding["force_friction"].mean() / sliding["force_normal"].mean()
    noise = sliding["force_normal"].std() / sliding["force_normal"].mean()
    print(f"mu {mu}: |F_f|/F_n {ratio:.4f}, F_n std {100 * noise:.2f} % of mean")
    tol = cfg.contact.impedance
    assert ratio == pytest.approx(mu, rel=tol)
    assert noise <= tol
    true = sliding["contact_force_n"]
    assert true.std() / true.mean() <= tol and true.mean() == pytest.approx(sliding["force_normal"].mean(), rel=tol)


def static_tilt_deg(cfg: SimConfig, k_a: float, normal: float, mu: float) -> float:
    """Pitch [deg] at which the controller's k_a theta balances the contact's moment about the
    CoM: the normal force on the lever l sin(theta) (the buckling moment) plus the friction
    mu F_n on the lever of the contact point, l cos(theta) + r."""
    from scipy.optimize import brentq

    l, r = cfg.vehicle.pole_length, cfg.vehicle.tip_radius
    return math.degrees(brentq(lambda th: k_a * th - normal * (l * math.sin(th) + mu * (l * math.cos(th) + r)),
                               0.0, 1.0))


def test_constant_gain_tilt_grows_with_friction(nominal):
    """The steady pitch under sliding friction is the moment balance's tilt (with each run's
    normal force) to 1 %, the contact law's tolerance (ContactConfig.impedance); fails if the
    friction's lever, the pitch stiffness or the contact-frame forces are off."""
    mus = [0.05, 0.2, 0.4, 0.6, 0.9]
    cfg = nominal.replace(task=dict(duration_s=8.0))
    _, tabs = run(ConstantPolicy(0.5, 0.5), [flat_wall(m) for m in mus], [0] * len(mus), cfg)
    k_a = float(impedance.physical_gains(np.full((1, 2), 0.5), cfg.controller)[0, 1])
    steady = [t[t["time"] > 5.5] for t in tabs]
    pitch = [s["pitch_error_deg"].mean() for s in steady]
    static = [static_tilt_deg(cfg, k_a, s["force_normal"].mean(), m) for s, m in zip(steady, mus)]
    print("steady pitch error [deg] vs friction:", dict(zip(mus, np.round(pitch, 3))),
          "moment balance:", np.round(static, 3))
    np.testing.assert_allclose(pitch, static, rtol=cfg.contact.impedance)
    assert np.all(np.diff(pitch) > 0)


def _patch_windows(surface, margin_in=0.1, margin_out=0.03):
    a = surface.arrays()
    return [(s + margin_in, e - margin_out) for s, e in zip(a["start"], a["end"])]


def test_teacher_halves_tilt_on_high_friction_without_oscillation(limit_cycle):
    """On eval-3patch's high-friction patch the teacher's mean |pitch| is at most half constant
    mid/mid's (the task's tilt criterion), and on no patch does its pitch ring at more than a tenth
    of k_a max's free-flight limit cycle. Fails if the teacher's friction schedule stops raising
    k_a with friction, or raises it past what the contact's friction damps."""
    cfg = SimConfig()
    surface = load_surfaces("eval-3patch")[0]
    seeds = [0, 1, 2, 3]
    _, const = run(ConstantPolicy(0.5, 0.5), [surface] * 4, seeds, cfg)
    _, teach = run(HandcraftedTeacher(), [surface] * 4, seeds, cfg)
    # steady part of each patch: from 0.1 m after the tip enters it to 3 cm before it leaves,
    # once sliding (t > 4.5 s); the transients of entering a patch are not oscillations
    windows = _patch_windows(surface)
    high = int(np.argmax([p.friction for p in surface.patches]))

    def on(tab, w):
        return tab[(tab["s_tip"] > w[0]) & (tab["s_tip"] < w[1]) & (tab["time"] > 4.5)]["pitch_deg"]

    c_high = np.mean([on(t, windows[high]).abs().mean() for t in const])
    t_high = np.mean([on(t, windows[high]).abs().mean() for t in teach])
    stds = [[on(t, w).std() for w in windows] for t in teach]
    print(f"mean |pitch| on the high-friction patch: teacher {t_high:.2f} deg vs constant mid "
          f"{c_high:.2f} deg (ratio {t_high / c_high:.2f}); teacher pitch std per patch {np.round(stds, 2)}")
    assert t_high <= 0.5 * c_high
    # the teacher's pitch gain at high friction sits near the delay bound (damped by friction):
    # on every patch what rings is an order of magnitude below the free-flight limit cycle of
    # k_a max (the amplitude of a sinusoid being sqrt(2) its std); a teacher whose k_a schedule
    # crossed the bound where the friction cannot damp it would cycle at that amplitude
    assert math.sqrt(2) * np.max(stds) <= 0.1 * limit_cycle


def test_sharp_2cm_step_is_climbed_under_the_teacher(nominal):
    """A 2 cm step is climbed: no termination, a pitch transient inside torque saturation, the tip
    held at the edge no longer than the reference takes to cross the map's blend, and sliding on
    beyond 1.5 m. Fails if the teacher's step mode, the map's blend of steps or the pitch loop's
    saturation margin break."""
    step = parse_surfaces("name: step2\npatches:\n- {length: 0.8, friction: 0.3}\n"
                          "- {length: 2.2, friction: 0.3, offset: 0.02}\n")[0]
    (r,), (tab,) = run(HandcraftedTeacher(), [step], [0], nominal)
    assert not r.terminated and np.isfinite(tab["pitch_deg"]).all()
    before = tab[(tab["s_tip"] > 0.4) & (tab["s_tip"] < 0.7)]["pitch_deg"].mean()
    transient = float((tab["pitch_deg"] - before).abs().max())
    speed = np.gradient(tab["s_tip"].to_numpy(), tab["time"].to_numpy())
    at_edge = (tab["s_tip"] > 0.74) & (tab["s_tip"] < 0.82)
    stall = float(((speed < 0.05) & at_edge).sum() * nominal.task.control_dt)
    # the pitch loop stays out of torque saturation (k_a max theta < the torque limit), and the
    # tip is held at the edge no longer than the reference takes to cross the map's blend of
    # the step (map_blend / slide_speed, 0.2 s): the blended map pulls the set point over it
    saturation = math.degrees(nominal.actuator.torque_limit / nominal.controller.k_a_range[1])
    crossing = nominal.task.map_blend / nominal.task.slide_speed
    print(f"2 cm step: pitch transient {transient:.1f} deg (saturation {saturation:.1f}), stall {stall:.2f} s "
          f"(blend crossing {crossing:.2f} s), final s {tab['s_tip'].iloc[-1]:.2f} m")
    assert transient <= saturation and stall <= crossing
    assert tab["s_tip"].iloc[-1] > 1.5                                  # got over and kept sliding
