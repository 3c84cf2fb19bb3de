import math

import numpy as np
import pytest

from vicdata.control.rotations import euler_to_quat, quat_to_mat
from vicdata.data.featurize import episode_signals
from vicdata.data.load import load_dataset
from vicdata.features import FeaturePipeline, PipelineError, contact_frame_wrench
from vicdata.features import lowpass


@pytest.mark.parametrize("fc", [0.5, 5.0, 12.0])
def test_lowpass_dc_gain_and_analytic_step_response(fc):
    """The filter at cutoff fc is the continuous lag tau y' = x - y, tau = 1 / (2 pi fc), sampled
    at fps: after a unit step it reaches 1 - e^-1 one tau later, within a sample, and follows
    1 - exp(-t / tau) at every sample (t from the sample before the step: the input is held over
    each period); a constant passes unchanged. Fails if alpha's formula, its cutoff units or the
    filter's start or recursion are wrong."""
    fps = 100.0
    tau = 1.0 / (2 * math.pi * fc)
    a = lowpass.alpha(fc, fps)
    x = np.r_[np.zeros(1), np.ones(299)]                       # step after the first sample
    y = lowpass.filter_offline(x, a)
    t = np.arange(300) / fps                                   # y[k] after k periods of the held step
    reached = t[np.argmax(y >= 1 - math.exp(-1))]
    assert abs(reached - tau) <= 1 / fps
    np.testing.assert_allclose(y, 1 - np.exp(-t / tau), rtol=0, atol=1e-12)
    np.testing.assert_allclose(lowpass.filter_offline(np.full(50, 3.7), a), 3.7, rtol=0, atol=1e-12)
    # online recursion gives the same numbers
    state = None
    online = []
    for v in x:
        state = lowpass.step(state, np.array([v]), a)
        online.append(state[0])
    np.testing.assert_allclose(online, y, rtol=0, atol=1e-15)


@pytest.mark.parametrize("pitch_deg, roll_deg", [(0, 0), (12, 0), (-7, 4)])
def test_projection_recovers_known_contact_forces(pitch_deg, roll_deg):
    fn, ff, mass, arm = 6.0, 2.5, 0.005, 0.45
    q = euler_to_quat(np.deg2rad([[roll_deg, pitch_deg, 0.0]]))
    R = quat_to_mat(q)[0]
    f_contact = np.array([-fn, 0.0, -ff])                     # wall on tool: pushes back, resists the slide
    g_body = R.T @ np.array([0, 0, -9.81])
    tool_weight = mass * g_body
    reading_force = -(R.T @ f_contact) - tool_weight          # what the body exerts on the pole
    moment = np.array([0.0, 0.3, 0.0])
    reading_torque = -(R.T @ moment) - np.cross([arm, 0, 0], tool_weight)
    out = contact_frame_wrench(np.r_[reading_force, reading_torque][None], q, mass, arm)
    assert out["normal"][0] == pytest.approx(fn, abs=1e-12)
    assert out["friction"][0] == pytest.approx(ff, abs=1e-12)
    assert out["friction"][0] / out["normal"][0] == pytest.approx(ff / fn)
    np.testing.assert_allclose(out["moment"][0], moment, atol=1e-12)


def test_online_step_by_step_equals_offline_vectorised_on_a_generated_dataset(tiny_dataset):
    ds = load_dataset(tiny_dataset, split="all")
    pipe = FeaturePipeline(ds.provenance["pipeline"])
    worst = 0.0
    for e, sl in ds.episode_slices().items():
        cols = {c: ds.numpy(c)[sl] for c in ds.columns}
        signals = episode_signals(cols)
        offline = pipe.transform(signals)
        state = pipe.start()
        online = np.stack([pipe.step({k: v[t:t + 1] for k, v in signals.items()}, state)[0]
                           for t in range(len(offline))])
        worst = max(worst, float(np.abs(online - offline).max()))
        # what generation computed online in float64 and stored as float32 is the same features
        stored = cols["observation.state"]
        np.testing.assert_allclose(stored, offline, rtol=1e-4, atol=1e-4)
    assert worst <= 1e-6


def test_pipeline_spec_errors_and_missing_signals():
    with pytest.raises(PipelineError, match="unknown key 'cutoff'"):
        FeaturePipeline({"name": "x", "contact": {"tool_mass": 0, "tool_arm": 0},
                         "features": [{"name": "a", "source": "gains", "cutoff": 3}]})
    with pytest.raises(PipelineError, match="feature set 'paper7': unknown"):
        FeaturePipeline.named("paper7")
    pipe = FeaturePipeline.named("paper6")
    with pytest.raises(PipelineError, match=r"missing signals \['wrench', 'quaternion'\]"):
        pipe.raw({"angular_velocity": np.zeros((1, 3)), "attitude_error": np.zeros((1, 3)),
                  "position_error": np.zeros((1, 3)), "linear_velocity": np.zeros((1, 3))})
    assert FeaturePipeline.named("rich").names[:6] == pipe.names


def test_squared_features_are_running_mean_squares():
    """power 2 squares before the low-pass: a constant input c gives c^2 at once (the filter starts
    at its first value); a +-a square wave gives a^2 exactly, whose plain low-pass decays to 0; and
    lp(x^2) - lp(x)^2 is the running variance of a noisy signal."""
    pipe = FeaturePipeline.named("paper6-rough")
    assert pipe.names[-3:] == ["force_normal_slow", "force_normal_sq_slow", "pitch_rate_sq_slow"]
    force = FeaturePipeline.named("paper6-force")                  # the same without the pitch rate
    assert force.names == pipe.names[:-1] and force.spec["features"] == pipe.spec["features"][:-1]
    twin = FeaturePipeline.named("paper6-force-lowpass")
    assert twin.names[6:] == force.names[6:] and twin.spec["features"][:6] == FeaturePipeline.named("paper6").spec["features"]
    spec = {"name": "sq", "contact": {"tool_mass": 0.0, "tool_arm": 0.0}, "features": [
        {"name": "w", "source": "angular_velocity", "index": 1, "cutoff_hz": 0.5},
        {"name": "w2", "source": "angular_velocity", "index": 1, "power": 2, "cutoff_hz": 0.5}]}
    p = FeaturePipeline(spec, 100.0)
    T = 2000
    wave = np.where(np.arange(T) % 2 == 0, 0.3, -0.3)
    out = p.transform({"angular_velocity": np.stack([np.zeros(T), wave, np.zeros(T)], 1)})
    np.testing.assert_allclose(out[:, 1], 0.09, rtol=1e-12)
    assert abs(out[-1, 0]) < 0.01
    rng = np.random.default_rng(0)
    noisy = 2.0 + 0.5 * rng.standard_normal(20000)
    out = p.transform({"angular_velocity": np.stack([np.zeros(20000), noisy, np.zeros(20000)], 1)})
    var = out[5000:, 1] - out[5000:, 0] ** 2
    assert abs(var.mean() - 0.25) < 0.02
    for bad in (3, 0, True, "2"):
        spec["features"][1]["power"] = bad
        with pytest.raises(PipelineError, match=r"features\[1\]\.power: expected one of \[1, 2\]"):
            FeaturePipeline(spec)


def test_highpassed_squares_are_running_variances_about_a_slow_mean():
    """highpass_hz subtracts the signal's own low-pass first: a constant or a slow ramp's offset
    gives 0 (the reference starts at the first sample), a unit step decays as (1 - a)^k; a
    +-A square wave on any offset gives its variance, up to the reference's ripple (no
    subtraction needed, unlike lp(x^2) - lp(x)^2); online == offline; raw() refuses (the value
    needs history)."""
    spec = {"name": "hp", "contact": {"tool_mass": 0.0, "tool_arm": 0.0}, "features": [
        {"name": "e_hp", "source": "position_error", "index": 0, "highpass_hz": 0.5},
        {"name": "e_hp_sq_slow", "source": "position_error", "index": 0, "highpass_hz": 0.5, "power": 2,
         "cutoff_hz": 0.5}]}
    p = FeaturePipeline(spec, 100.0)
    a = lowpass.alpha(0.5, 100.0)
    T = 3000
    sig = lambda x: {"position_error": np.stack([x, np.zeros(T), np.zeros(T)], 1)}     # noqa: E731
    np.testing.assert_allclose(p.transform(sig(np.full(T, -0.07))), 0.0, atol=1e-15)
    step = np.r_[np.zeros(1), np.ones(T - 1)]
    k = np.arange(1, T)
    np.testing.assert_allclose(p.transform(sig(step))[1:, 0], (1 - a) ** k, rtol=0, atol=1e-12)
    wave = -0.07 + np.where(np.arange(T) % 2 == 0, 0.002, -0.002)
    out = p.transform(sig(wave))
    # the offset is gone; the reference ripples by r = a A / (2 - a), so x - ref = +-A 2 (1 - a) / (2 - a)
    assert out[-1, 1] == pytest.approx((0.002 * 2 * (1 - a) / (2 - a)) ** 2, rel=1e-9)
    state = p.start()
    online = np.stack([p.step({k2: v[t:t + 1] for k2, v in sig(wave).items()}, state)[0] for t in range(T)])
    np.testing.assert_allclose(online, out, rtol=0, atol=1e-15)
    with pytest.raises(PipelineError, match=r"raw\(\) of high-passed features \(\['e_hp', 'e_hp_sq_slow'\]\) needs their history"):
        p.raw(sig(wave))
    terrain = FeaturePipeline.named("paper6-terrain")
    assert terrain.names[:8] == FeaturePipeline.named("paper6-force").names
    assert terrain.names[8:] == ["normal_error_hp_sq_slow"] and list(terrain.highpass) == [False] * 8 + [True]
    spec["features"][0]["highpass_hz"] = -1
    with pytest.raises(PipelineError, match=r"features\[0\]\.highpass_hz: expected a number >= 0, got -1"):
        FeaturePipeline(spec)


def test_slow_variance_remembers_rock_across_a_smooth_patch():
    """paper6-memory: 2 s of rock-like normal error (2 mm RMS) then a flat stretch (0.15 mm): both
    log variances sit decades above a flat wall's on the rock and decay at their filters' rates
    after it (log drop per second 2 pi f_c: pi at 0.5 Hz, 0.63 at 0.1 Hz); 2 s into the flat
    stretch the 0.5 Hz one reads a flat wall, the 0.1 Hz one still reads rock."""
    from vicdata.features.catalogue import k_l_inputs
    MEMORY_K_L = k_l_inputs("paper6-memory")
    full = FeaturePipeline.named("paper6-memory")
    assert set(MEMORY_K_L) <= set(full.names) and full.names[:10] == FeaturePipeline.named("paper6-towers").names
    spec = {"name": "mem", "contact": {"tool_mass": 0.0, "tool_arm": 0.0},
            "features": [f for f in full.spec["features"] if f["name"].startswith("normal_error_var")]}
    p = FeaturePipeline(spec, 100.0)
    rng = np.random.default_rng(0)
    T, rock = 600, 200
    sig = lambda x: {"position_error": np.stack([x - 0.07, np.zeros(T), np.zeros(T)], 1)}     # noqa: E731
    out = p.transform(sig(np.r_[rng.normal(0.0, 2e-3, rock), rng.normal(0.0, 1.5e-4, T - rock)]))
    flat = p.transform(sig(rng.normal(0.0, 1.5e-4, T)))[-1]
    assert (out[rock - 1] - flat > 4.5).all()                                   # rock: decades above flat
    np.testing.assert_allclose(out[rock + 100] - out[rock],
                               [100 * np.log(1 - lowpass.alpha(f, 100.0)) for f in (0.5, 0.1)], atol=0.2)
    assert abs(out[rock + 200, 0] - flat[0]) < 0.5 and out[rock + 200, 1] - flat[1] > 3.0


def test_fast_variance_and_normal_velocity_see_a_wall_fall_away():
    """paper6-motion: the wall steps 1 cm down under a tip resting on it (the normal error steps by
    1 cm, the vehicle then moves towards the wall at 0.1 m/s). Both log variances jump by decades
    above the flat wall's at once; in the first two periods the 5 Hz one reads ~7x the 0.5 Hz one
    (log about +2, asserted > 1.5: its low-pass has covered most of its response, the slower one a
    small part), and a second later it is far below the 0.5 Hz one (log more than 2 lower: it
    follows the 0.5 Hz high-passed error as that decays, back at the flat level within ~2 s,
    while the slow one still remembers the step). velocity_normal is the world-x velocity as measured."""
    from vicdata.features.catalogue import k_l_inputs
    MOTION_K_L = k_l_inputs("paper6-motion")
    full = FeaturePipeline.named("paper6-motion")
    assert set(MOTION_K_L) <= set(full.names)
    assert full.names[:len(FeaturePipeline.named("paper6-memory").names)] == FeaturePipeline.named("paper6-memory").names
    spec_of = {f["name"]: f for f in full.spec["features"]}
    assert spec_of["normal_error_var_fast_log"] == {**spec_of["normal_error_var_log"], "name": "normal_error_var_fast_log",
                                                    "cutoff_hz": 5.0}
    assert spec_of["velocity_normal"] == {"name": "velocity_normal", "source": "linear_velocity", "index": 0}
    keep = ("normal_error_var_log", "normal_error_var_fast_log", "velocity_normal")
    spec = {"name": "motion", "contact": {"tool_mass": 0.0, "tool_arm": 0.0},
            "features": [f for f in full.spec["features"] if f["name"] in keep]}
    p = FeaturePipeline(spec, 100.0)
    rng = np.random.default_rng(0)
    T, step = 400, 200
    err = rng.normal(0.0, 1.5e-4, T)
    err[step:] += 0.01
    vel = np.zeros((T, 3))
    vel[step:, 0] = 0.1
    out = p.transform({"position_error": np.stack([err, np.zeros(T), np.zeros(T)], 1), "linear_velocity": vel})
    slow, fast, v = out[:, 0], out[:, 1], out[:, 2]
    assert abs(fast[step - 1] - slow[step - 1]) < 0.5                  # the flat wall: the same level
    assert fast[step + 1] - fast[step - 1] > 5.0 and slow[step + 1] - slow[step - 1] > 5.0
    assert (fast[step + 1:step + 3] - slow[step + 1:step + 3] > 1.5).all()
    assert slow[step + 100] - fast[step + 100] > 2.0
    np.testing.assert_allclose(v, vel[:, 0])


def test_normalisation_from_dataset_stats(tiny_dataset):
    from vicdata.features import normalize

    ds = load_dataset(tiny_dataset, split="all")
    st = ds.stats["observation.state"]
    x = normalize(ds.numpy("observation.state").astype(np.float64), np.array(st["mean"]), np.array(st["std"]))
    np.testing.assert_allclose(x.mean(0), 0.0, atol=1e-5)
    np.testing.assert_allclose(x.std(0), 1.0, atol=1e-5)
    assert st["count"] == [len(ds)]
    const = normalize(np.ones((4, 1)), np.ones(1), np.zeros(1))
    assert np.all(np.isfinite(const)) and np.all(const == 0)


def test_ratios_and_logs_of_filtered_features_by_hand():
    """divide_by / divide_power / divide_floor and log_floor, on three rows by hand, the same
    online (step by step), offline (transform) and memoryless (raw); a ratio of a low-passed
    force over its own slow mean is 1 at any steady force (gain-invariant) and a bad spec is named."""
    spec = {"name": "ratios", "version": 1, "contact": {"tool_mass": 0.005, "tool_arm": 0.45},
            "features": [{"name": "a", "source": "position_error", "index": 0},
                         {"name": "d", "source": "position_error", "index": 1},
                         {"name": "r", "source": "position_error", "index": 0, "divide_by": "d",
                          "divide_power": 2, "divide_floor": 0.5},
                         {"name": "q", "source": "position_error", "index": 0, "divide_by": "d", "divide_floor": 0.5,
                          "log_floor": 0.1},
                         {"name": "l", "source": "position_error", "index": 0, "log_floor": 0.1}]}
    pipe = FeaturePipeline(spec, 100.0)
    err = np.array([[1.0, 2.0, 0.0], [4.0, 0.1, 0.0], [0.05, 1.0, 0.0]])
    want = np.array([[1.0, 2.0, 1.0 / 4.0, math.log(0.5), 0.0],
                     [4.0, 0.1, 4.0 / 0.25, math.log(8.0), math.log(4.0)],
                     [0.05, 1.0, 0.05, math.log(0.1), math.log(0.1)]])
    np.testing.assert_allclose(pipe.transform({"position_error": err}), want, rtol=1e-12)
    np.testing.assert_allclose(pipe.raw({"position_error": err}), want, rtol=1e-12)
    state = pipe.start()
    online = np.concatenate([pipe.step({"position_error": err[k:k + 1]}, state) for k in range(3)])
    np.testing.assert_allclose(online, want, rtol=1e-12)
    # gain invariance: a force (any level) over its own 0.5 Hz mean reads 1 once steady
    rel = {"name": "rel", "version": 1, "contact": {"tool_mass": 0.005, "tool_arm": 0.45},
           "features": [{"name": "f", "source": "position_error", "index": 0, "cutoff_hz": 5.0},
                        {"name": "slow", "source": "position_error", "index": 0, "cutoff_hz": 0.5},
                        {"name": "f_rel", "source": "position_error", "index": 0, "cutoff_hz": 5.0,
                         "divide_by": "slow", "divide_floor": 0.2}]}
    for level in (1.5, 4.0):
        e = np.zeros((1000, 3))
        e[:, 0] = level
        np.testing.assert_allclose(FeaturePipeline(rel, 100.0).transform({"position_error": e})[-1, 2], 1.0, rtol=1e-9)
    bad = {**spec, "features": spec["features"][:2] + [{**spec["features"][2], "divide_by": "nope"}]}
    with pytest.raises(PipelineError, match=r"features\[2\]\.divide_by: 'nope' is not another feature"):
        FeaturePipeline(bad)
    bad = {**spec, "features": spec["features"][:2] + [{**spec["features"][2], "divide_floor": 0.0}]}
    with pytest.raises(PipelineError, match=r"features\[2\]\.divide_floor: expected a number > 0 with divide_by"):
        FeaturePipeline(bad)


def test_history_window_lags_by_hand_and_online_equals_offline(tiny_dataset):
    """A window of 3 taps 2 ticks apart over a ramp reads t, t - 2, t - 4, held at tick 0 before
    the episode started; online step by step equals offline on recorded episodes; a restart
    refills the window with the new episode's first value."""
    from vicdata.features import history

    ramp = np.arange(6, dtype=float)[:, None] * np.array([[1.0, 10.0]])          # (T, F=2)
    off = history.offline(ramp, taps=3, stride=2)
    np.testing.assert_array_equal(off[:, :2], ramp)
    np.testing.assert_array_equal(off[:, 2], [0, 0, 0, 1, 2, 3])                   # feature 0, 2 ticks ago
    np.testing.assert_array_equal(off[:, 5], [0, 0, 0, 0, 0, 10])                  # feature 1, 4 ticks ago
    line, on = None, []
    for t in range(6):
        w, line = history.step(line, ramp[t:t + 1], 3, 2)
        on.append(w[0])
    np.testing.assert_array_equal(np.array(on), off)
    assert history.names(["a", "b"], 3, 0.02) == ["a", "b", "a@-0.02s", "b@-0.02s", "a@-0.04s", "b@-0.04s"]

    ds = load_dataset(tiny_dataset, split="all")
    spec = {**ds.provenance["pipeline"], "history": {"window_s": 0.3, "spacing_s": 0.1}}
    pipe = FeaturePipeline(spec)
    base = FeaturePipeline(ds.provenance["pipeline"])
    assert pipe.history == (4, 10) and len(pipe.names) == 4 * len(base.names) and pipe.base_names == base.names
    state = None
    for e, sl in list(ds.episode_slices().items())[:2]:
        cols = {c: ds.numpy(c)[sl] for c in ds.columns}
        signals = episode_signals(cols)
        if state is None:                        # the second episode restarts a running state
            state = pipe.start()
            pipe.step({k: v[5:6] for k, v in signals.items()}, state)
        offline = pipe.transform(signals)
        np.testing.assert_allclose(offline[:, :len(base.names)], base.transform(signals), atol=0)
        np.testing.assert_allclose(offline[30, -len(base.names):], offline[0, :len(base.names)], atol=0)
        online = [pipe.restart({k: v[:1] for k, v in signals.items()}, state, [0])[0]]
        online += [pipe.step({k: v[t:t + 1] for k, v in signals.items()}, state)[0] for t in range(1, 80)]
        assert np.abs(np.array(online) - offline[:80]).max() <= 1e-9


def test_history_spec_errors():
    spec = dict(FeaturePipeline.named("paper6").spec)
    with pytest.raises(PipelineError, match=r"history.spacing_s: expected a multiple of the control period \(1/100 s\), got 0.015"):
        FeaturePipeline({**spec, "history": {"window_s": 0.3, "spacing_s": 0.015}})
    with pytest.raises(PipelineError, match="history.window_s: expected a positive multiple of spacing_s"):
        FeaturePipeline({**spec, "history": {"window_s": 0.25, "spacing_s": 0.1}})
    with pytest.raises(PipelineError, match="unknown key 'taps'"):
        FeaturePipeline({**spec, "history": {"window_s": 0.3, "spacing_s": 0.1, "taps": 4}})
    with pytest.raises(PipelineError, match="raw\\(\\) of a history window"):
        FeaturePipeline.named("paper6-force-window").raw({})


def test_feature_set_files_are_checked_and_every_named_set_builds(tmp_path, monkeypatch):
    """Breaks if a set file may carry another name than its file's, or k_l inputs it lacks."""
    from vicdata.features import catalogue
    from vicdata.features.pipeline import PipelineError

    for name in catalogue.set_names():
        assert FeaturePipeline.named(name).spec["name"] == name
    assert catalogue.k_l_inputs("paper6-towers")[-1] == "normal_error_var_log"
    with pytest.raises(PipelineError, match="names no k_l tower inputs"):
        catalogue.k_l_inputs("paper6")
    monkeypatch.setattr(catalogue, "_SET_DIR", tmp_path)
    catalogue._read.cache_clear()
    try:
        (tmp_path / "mine.yaml").write_text("name: other\nversion: 1\nfeatures: [{name: a, source: gains}]\n")
        with pytest.raises(PipelineError, match=r"mine.yaml: name: expected 'mine'"):
            catalogue.set_names()
        catalogue._read.cache_clear()
        (tmp_path / "mine.yaml").write_text("name: mine\nversion: 1\nfeatures: [{name: a, source: gains}]\n"
                                            "k_l_inputs: [a, b]\n")
        with pytest.raises(PipelineError, match=r"k_l_inputs: \['b'\] are not features"):
            catalogue.set_names()
    finally:
        catalogue._read.cache_clear()
