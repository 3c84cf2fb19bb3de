"""Physics acceptance: free flight, the stability bound, contact statics, sliding friction,
tilt vs friction, the teacher on eval-3patch and a sharp 2 cm step."""
import numpy as np
import pytest
from conftest import flat_wall

from vicdata.config import SimConfig
from vicdata.policies import ConstantPolicy, HandcraftedTeacher
from vicdata.sim.batched import run_batch
from vicdata.sim.table import step_table
from vicdata.surfaces import load_surfaces, parse_surfaces


def run(policy, surfaces, seeds, cfg):
    results = run_batch(surfaces, seeds, policy, cfg)
    return results, [step_table(r.steps, cfg) for r in results]


def test_free_flight_settles_from_5cm_5deg_at_mid_gains(nominal):
    cfg = nominal.replace(task=dict(duration_s=4.0, hover_s=10.0, init_position_offset=(0.03, 0.03, 0.03),
                                    init_attitude_offset_deg=(3.0, 3.0, 3.0)))
    (r,), _ = run(ConstantPolicy(0.5, 0.5), [flat_wall(0.3)], [0], cfg)
    t = r.steps["time"][:, 0]
    pos = np.linalg.norm(r.steps["position_error"], axis=1)
    att = np.rad2deg(np.linalg.norm(r.steps["attitude_error"], axis=1))
    assert pos[0] == pytest.approx(0.052, abs=0.001) and att[0] == pytest.approx(5.2, abs=0.1)
    late = t >= 3.0
    print(f"after 3 s: position error {1000 * pos[late].max():.2f} mm, attitude {att[late].max():.3f} deg")
    assert pos[late].max() < 0.005 and att[late].max() < 0.5


def _late_pitch_amplitude(cfg):
    _, (tab,) = run(ConstantPolicy(1.0, 1.0), [flat_wall(0.3)], [0], cfg)
    return float(tab["pitch_deg"][tab["time"] > 3.0].abs().max())


def test_stability_bound_on_pitch_stiffness_and_delay(nominal):
    cfg = nominal.replace(task=dict(duration_s=5.0, hover_s=10.0, init_attitude_offset_deg=(0.0, 5.0, 0.0)))
    k16 = cfg.replace(controller=dict(k_a_range=(10.0, 16.0)))
    stable = _late_pitch_amplitude(k16)                                              # k_a 16, 30 ms
    too_stiff = _late_pitch_amplitude(cfg)                                           # k_a max = 24, 30 ms
    too_slow = _late_pitch_amplitude(k16.replace(actuator=dict(delay_s=0.05)))
    print(f"late pitch amplitude in free flight: k_a 16 {stable:.3f} deg, k_a max 24 {too_stiff:.2f} deg, "
          f"k_a 16 with 50 ms delay {too_slow:.2f} deg")
    assert cfg.controller.k_a_range == (10.0, 24.0)
    assert stable < 0.1
    assert too_stiff > 3.0 and too_slow > 3.0


def test_friction_damps_the_stiffest_pitch_gain_in_contact(nominal):
    """k_a max limit-cycles in free flight (above) but not while sliding on a high-friction wall:
    the friction of the contact damps the pitch loop, which is why the teacher raises k_a there."""
    cfg = nominal.replace(task=dict(duration_s=9.0))
    _, (tab,) = run(ConstantPolicy(0.0, 1.0), [flat_wall(0.7)], [0], cfg)
    _, (low,) = run(ConstantPolicy(0.0, 1.0), [flat_wall(0.05)], [0], cfg)
    late = lambda t: t[t["time"] > 6.0]  # noqa: E731
    swing, swing_low = (float(late(t)["pitch_deg"].std()) for t in (tab, low))
    rate, rate_low = (float(np.sqrt((late(t)["pitch_rate_dps"] ** 2).mean())) for t in (tab, low))
    print(f"k_a max sliding: pitch std {swing:.2f} deg / rate RMS {rate:.1f} deg/s at mu 0.7; "
          f"{swing_low:.2f} deg / {rate_low:.1f} deg/s at mu 0.05")
    assert swing < 1.0 and swing_low > 2.0 and rate_low > 3 * rate


@pytest.mark.parametrize("pi_l", [0.0, 0.5, 1.0])
def test_steady_contact_normal_force_is_k_delta(nominal, pi_l):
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
    cfg = nominal.replace(task=dict(duration_s=9.0))
    (r,), (tab,) = run(ConstantPolicy(0.5, 0.5), [flat_wall(mu)], [0], cfg)
    sliding = tab[tab["time"] > 5.0]
    ratio = sliding["force_friction"].mean() / sliding["force_normal"].mean()
    noise = sliding["force_normal"].std() / sliding["force_normal"].mean()
    print(f"mu {mu}: |F_f|/F_n {ratio:.4f}, F_n std {100 * noise:.1f} % of mean")
    assert ratio == pytest.approx(mu, rel=0.10)
    assert noise <= 0.10
    true = sliding["contact_force_n"]
    assert true.std() / true.mean() <= 0.10 and true.mean() == pytest.approx(sliding["force_normal"].mean(), rel=0.01)


def test_constant_gain_tilt_grows_with_friction(nominal):
    mus = [0.05, 0.2, 0.4, 0.6, 0.9]
    cfg = nominal.replace(task=dict(duration_s=8.0))
    _, tabs = run(ConstantPolicy(0.5, 0.5), [flat_wall(m) for m in mus], [0] * len(mus), cfg)
    pitch = [t["pitch_error_deg"][t["time"] > 5.5].mean() for t in tabs]
    print("steady pitch error [deg] vs friction:", dict(zip(mus, np.round(pitch, 2))))
    assert np.all(np.diff(pitch) > 0.3)


def _patch_windows(surface, margin_in=0.1, margin_out=0.03):
    a = surface.arrays()
    return [(s + margin_in, e - margin_out) for s, e in zip(a["start"], a["end"])]


def test_teacher_halves_tilt_on_high_friction_without_oscillation():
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
    # a ring of up to ~0.9 deg std was measured in one of the four episodes, none above 1 deg
    assert np.max(stds) <= 1.0


def test_sharp_2cm_step_is_climbed_under_the_teacher(nominal):
    step = parse_surfaces("name: step2\npatches:\n- {length: 0.8, friction: 0.3}\n"
                          "- {length: 2.2, friction: 0.3, offset: 0.02}\n")[0]
    (r,), (tab,) = run(HandcraftedTeacher(), [step], [0], nominal)
    assert not r.terminated and np.isfinite(tab["pitch_deg"]).all()
    before = tab[(tab["s_tip"] > 0.4) & (tab["s_tip"] < 0.7)]["pitch_deg"].mean()
    transient = float((tab["pitch_deg"] - before).abs().max())
    speed = np.gradient(tab["s_tip"].to_numpy(), tab["time"].to_numpy())
    at_edge = (tab["s_tip"] > 0.74) & (tab["s_tip"] < 0.82)
    stall = float(((speed < 0.05) & at_edge).sum() * nominal.task.control_dt)
    print(f"2 cm step: pitch transient {transient:.1f} deg, stall {stall:.2f} s, "
          f"final s {tab['s_tip'].iloc[-1]:.2f} m")
    assert transient <= 30.0 and stall <= 2.0
    assert tab["s_tip"].iloc[-1] > 1.5                                  # got over and kept sliding
