"""MCAP: export/ingest round trip, alignment of a flight-like log, damage, mapping errors, compare."""
import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap_ros2.writer import Writer
from typer.testing import CliRunner

from conftest import steady_slide, truth_at
from vicdata.cli import app
from vicdata.data.load import load_dataset
from vicdata.data.validate import validate
from vicdata.flight import ros_messages as ros
from vicdata.flight.export import BASE_TIME, export_mcap
from vicdata.flight.ingest import ingest
from vicdata.flight.mapping import DATATYPES, DEFAULT, MappingError, load_mapping
from vicdata.flight.mcap_io import LogError


@pytest.fixture(scope="module")
def flights(tmp_path_factory):
    from vicdata.flight.synth import synth_flights

    out = tmp_path_factory.mktemp("flights")
    truths = synth_flights(out, count=2, seed=3, duration=6.0)
    return out, truths


def test_export_then_ingest_round_trip(tiny_dataset, tmp_path):
    res = export_mcap(tiny_dataset, [0, 3], tmp_path / "rt.mcap")
    assert res["messages"] > 5000
    # a simulated sensor has no bias: auto tare finds almost none (the approach's inertia), and
    # the exact round trip is checked untared
    auto = ingest([tmp_path / "rt.mcap"], tmp_path / "rt-auto")
    assert np.abs(auto["logs"][0]["ft_tare"]["bias"][:3]).max() < 1e-3
    assert auto["logs"][0]["ft_tare"]["threshold_n"] == pytest.approx(0.5)
    (tmp_path / "untared.yaml").write_text("ft_tare: none\n")
    prov = ingest([tmp_path / "rt.mcap"], tmp_path / "rt", tmp_path / "untared.yaml")
    assert validate(tmp_path / "rt") == []
    src, back = load_dataset(tiny_dataset, "all"), load_dataset(tmp_path / "rt", "all")
    assert len(prov["episodes"]) == 2
    slices_src, slices_back = src.episode_slices(), back.episode_slices()
    # exported episode k starts at BASE_TIME + k * (5 s + 5 s gap); ingested episodes begin at
    # (contact onset - approach) on the same frame grid, so frames line up exactly
    for k, (e_src, e_back) in enumerate(zip([0, 3], [0, 1])):
        start = prov["episodes"][e_back]["start_time"] - (BASE_TIME + k * 10.0)
        offset = int(round(start * 100))
        a, b = slices_src[e_src], slices_back[e_back]
        n = b.stop - b.start
        for col, tol in [("observation.position", 1e-5), ("observation.quaternion", 1e-6),
                         ("observation.linear_velocity", 1e-5), ("observation.angular_velocity", 1e-6),
                         ("observation.wrench", 1e-5), ("observation.imu_accel", 1e-5),
                         ("observation.reference_position", 1e-5), ("observation.gains", 1e-6),
                         ("observation.position_error", 1e-5), ("observation.attitude_rpy", 1e-5)]:
            want = src.numpy(col)[a][offset:offset + n]
            np.testing.assert_allclose(back.numpy(col)[b], want, atol=tol, err_msg=col)
        # the features are recomputed from the start of the ingested episode: compare after
        # the low-pass has forgotten its start (5 time constants of a 5 Hz filter = 0.16 s)
        np.testing.assert_allclose(back.numpy("observation.state")[b][50:],
                                   src.numpy("observation.state")[a][offset + 50:offset + n], atol=1e-3)
    assert "privileged.friction" in prov["missing"] and "action" in prov["missing"]
    assert "privileged.friction" not in back.features and "action" not in back.features


def test_flight_like_log_is_aligned_within_one_frame_and_dropouts_flagged(flights, tmp_path):
    out, truths = flights
    truth = truths[0]
    prov = ingest([truth["file"]], tmp_path / "fl")
    time_info = prov["logs"][0]["time"]
    assert time_info["wrench"]["rate_hz"] == pytest.approx(500, rel=0.01)
    assert time_info["imu"]["rate_hz"] == pytest.approx(200, rel=0.01)
    # the estimated clock offsets undo the synthetic ones (+3.2 ms IMU, -7.5 ms F/T) up to latency
    assert time_info["imu"]["clock_offset_s"] == pytest.approx(-0.0032, abs=0.0015)
    assert time_info["wrench"]["clock_offset_s"] == pytest.approx(0.0075, abs=0.0015)
    ds = load_dataset(tmp_path / "fl", "all")
    ep = prov["episodes"][0]
    t_frames = ep["start_time"] - truth["t0"] + np.arange(ep["length"]) / 100.0
    # ground truth (1 kHz) at the frame times, shifted by candidate lags: the best lag is 0
    pos = ds.numpy("observation.position")
    z_truth = lambda shift: np.interp(t_frames + shift, truth["time"], truth["position"][:, 2])  # noqa: E731
    x_truth = lambda shift: np.interp(t_frames + shift, truth["time"], truth["position"][:, 0])  # noqa: E731
    errors = {k: np.sqrt(np.mean((pos[:, 2] - z_truth(k / 100)) ** 2 + (pos[:, 0] - x_truth(k / 100)) ** 2))
              for k in range(-3, 4)}
    assert min(errors, key=errors.get) in (-1, 0, 1), errors
    assert errors[0] < 1e-3
    # motion-capture dropouts are flagged on exactly the frames inside them, not hidden
    flags = ds.numpy("flight.dropout")
    odo = ds.features["flight.dropout"]["names"].index("odometry")
    lost = np.interp(t_frames, truth["time"], truth["lost"].astype(float)) > 0.5
    assert lost.sum() >= 5
    assert flags[lost, odo].mean() > 0.9
    assert flags[~lost, odo].mean() < 0.05
    assert ep["dropout_frames"]["odometry"] == int(flags[:, odo].sum())


def test_truncated_log_errors_or_is_salvaged(flights, tmp_path):
    out, truths = flights
    raw = Path(truths[1]["file"]).read_bytes()
    bad = tmp_path / "cut.mcap"
    bad.write_bytes(raw[: int(len(raw) * 0.6)])
    res = CliRunner().invoke(app, ["ingest", str(bad), "--out", str(tmp_path / "no")])
    assert res.exit_code == 2 and "Traceback" not in res.output
    line = res.output.strip().splitlines()
    assert len(line) == 1 and f"{bad}: damaged at byte" in line[0] and "pass --salvage" in line[0]
    assert not (tmp_path / "no").exists()
    prov = ingest([bad], tmp_path / "salv", salvage=True)
    salvaged = prov["logs"][0]["salvaged"]
    assert salvaged["messages"] > 1000 and salvaged["bytes_read"] <= len(raw) * 0.6
    stored = json.loads((tmp_path / "salv" / "meta" / "vicdata.json").read_text())
    assert stored["logs"][0]["salvaged"] == salvaged


def _write_log(path, nan_wrench_at=(), topics=None):
    """A 6 s log at 100 Hz: hover, then contact from 2 s on (normal force 5 N)."""
    topics = topics or DEFAULT["topics"]
    with open(path, "wb") as f:
        w = Writer(f)
        sch = {r: w.register_msgdef(DATATYPES[r], ros.msgdef(DATATYPES[r]))
               for r in ("odometry", "imu", "wrench", "reference")}
        for k in range(600):
            t = 100.0 + k / 100
            ns = int(round(t * 1e9))
            force = 5.0 if k >= 200 else 0.0
            wr = [force, 0.0, 0.049, 0.0, -0.022, 0.0]
            if k in nan_wrench_at:
                wr[0] = float("nan")
            for role, msg in (("odometry", ros.odometry(t, [-0.6, 0, 1 + 0.001 * k], [1, 0, 0, 0], [0, 0, 0.1], [0, 0, 0])),
                              ("imu", ros.imu(t, [0, 0, 0], [0, 0, 9.81])),
                              ("wrench", ros.wrench(t, wr)),
                              ("reference", ros.pose_stamped(t, [-0.6, 0, 1 + 0.001 * k], [1, 0, 0, 0]))):
                w.write_message(topics[role], sch[role], msg, log_time=ns, publish_time=ns)
        w.finish()


def test_nonfinite_values_are_reported_and_flagged(tmp_path):
    _write_log(tmp_path / "nan.mcap", nan_wrench_at=(300, 301, 450))
    res = CliRunner().invoke(app, ["ingest", str(tmp_path / "nan.mcap"), "--out", str(tmp_path / "nan")])
    assert res.exit_code == 0, res.output
    assert "wrench: 3 non-finite sample(s) dropped, frames flagged" in res.output
    ds = load_dataset(tmp_path / "nan", "all")
    names = ds.features["flight.nonfinite"]["names"]
    flagged = ds.numpy("flight.nonfinite")[:, names.index("wrench")]
    assert 3 <= flagged.sum() <= 9
    assert np.all(np.isfinite(ds.numpy("observation.wrench")))
    prov = ds.provenance
    assert prov["logs"][0]["nonfinite"] == {"wrench": 3}
    assert prov["episodes"][0]["contact_onset_s"] == pytest.approx(2.0, abs=0.011)
    # the optional topics are absent, and so are their fields — never zero-filled
    assert "observation.gains" not in ds.features and "observation.gains" in prov["missing"]


def test_missing_topics_list_found_and_expected(tmp_path):
    _write_log(tmp_path / "odd.mcap", topics={**DEFAULT["topics"], "wrench": "/my/ft"})
    with pytest.raises(LogError) as err:
        ingest([tmp_path / "odd.mcap"], tmp_path / "x")
    msg = str(err.value)
    assert "topics for ['wrench'] not found" in msg and "/vicdata/wrench" in msg and "/my/ft" in msg
    (tmp_path / "map.yaml").write_text("topics: {wrench: /my/ft}\n")
    ingest([tmp_path / "odd.mcap"], tmp_path / "y", mapping_path=tmp_path / "map.yaml")
    assert validate(tmp_path / "y") == []


@pytest.mark.parametrize("text, fragment", [
    ("topics: {odom: /x}\n", ": topics: unknown key 'odom'"),
    ("fps: fast\n", ": fps: expected a number, got 'fast'"),
    ("ft_mount: {rpy_deg: [0, 0]}\n", ": ft_mount.rpy_deg: expected a list of 3 numbers"),
    ("twist_frame: sideways\n", ": twist_frame: expected one of ['body', 'world']"),
    ("colour: red\n", ": unknown key 'colour'"),
    ("surface_mount: {rpy_deg: [0, 90]}\n", ": surface_mount.rpy_deg: expected a list of 3 numbers"),
    ("gains_units: kN\n", ": gains_units: expected one of ['normalised', 'physical'], got 'kN'"),
    ("ft_tare: sometimes\n", ": ft_tare: expected auto, none or {window_s: [t0, t1]}"),
    ("ft_tare: {window_s: [3, 1]}\n", ": ft_tare: expected auto, none or {window_s: [t0, t1]}"),
    ("gain_ranges: {k_l: [150, 20]}\n", ": gain_ranges.k_l: expected [low, high]"),
    ("body_frame: nwu\n", ": body_frame: expected one of ['flu', 'frd'], got 'nwu'"),
    ("world_frame: ecef\n", ": world_frame: expected one of ['enu', 'ned'], got 'ecef'"),
    ("tool: {tip: [0.6, 0]}\n", ": tool.tip: expected a list of 3 numbers, got [0.6, 0]"),
    ("gains_constant: [50]\n", ": gains_constant: expected a list of 2 numbers, got [50]"),
    ("gains_constant: [.nan, 10]\n", ": gains_constant: expected 2 finite numbers [k_l, k_a]"),
    ("topics: {gains: /g}\ngains_constant: [50, 10]\n", ": gains_constant: the mapping also names a gains topic"),
])
def test_mapping_errors_name_the_key(tmp_path, text, fragment):
    (tmp_path / "m.yaml").write_text(text)
    with pytest.raises(MappingError) as err:
        load_mapping(tmp_path / "m.yaml")
    assert fragment in str(err.value) and str(tmp_path / "m.yaml") in str(err.value)


def test_compare_writes_plot_and_table(tiny_dataset, flights, tmp_path):
    out, truths = flights
    ingest([t["file"] for t in truths], tmp_path / "fl")
    res = CliRunner().invoke(app, ["compare", str(tiny_dataset), str(tmp_path / "fl"), "--out", str(tmp_path / "cmp")])
    assert res.exit_code == 0, res.output
    import pandas as pd
    table = pd.read_csv(tmp_path / "cmp" / "compare.csv")
    assert set(table["signal"]) == {"pitch_deg", "k_l", "k_a", "force_normal", "force_friction"}
    assert np.isfinite(table["rmse"]).all()
    delays = table.set_index("signal")["delay_s"]
    assert np.isfinite(delays[["pitch_deg", "force_normal"]]).all() and delays.drop(["pitch_deg", "force_normal"]).isna().all()
    assert (tmp_path / "cmp" / "compare.png").stat().st_size > 20_000
    assert "| pitch_deg [deg] |" in (tmp_path / "cmp" / "compare.md").read_text()


def test_compare_recovers_a_known_delay(flights, tmp_path, monkeypatch):
    """The flights compared with themselves, the second copy's pitch delayed by 0.12 s and its
    normal force advanced by 0.07 s after the (unchanged) contact onset: compare reports +0.12
    and -0.07 s and no error on the untouched signals. Fails if the delay's sign, its units or
    its search (within +-0.5 s) break, or if the signals are paired up wrongly."""
    from vicdata.flight import compare as cmp

    out, truths = flights
    ingest([t["file"] for t in truths], tmp_path / "fl")
    real = cmp._episodes
    calls = []

    def shifted(dataset, threshold):
        fps, eps = real(dataset, threshold)
        calls.append(dataset)
        if len(calls) == 2:                                   # the flight side
            for _, sig in eps:
                p, f = sig["pitch_deg"], sig["force_normal"]
                sig["pitch_deg"] = np.r_[np.full(12, p[0]), p[:-12]]
                sig["force_normal"] = np.r_[f[7:], np.full(7, f[-1])]
        return fps, eps

    monkeypatch.setattr(cmp, "_episodes", shifted)
    table = cmp.compare(tmp_path / "fl", tmp_path / "fl", tmp_path / "cmp")["table"].set_index("signal")
    assert table.loc["pitch_deg", "delay_s"] == pytest.approx(0.12, abs=1e-9)
    assert table.loc["force_normal", "delay_s"] == pytest.approx(-0.07, abs=1e-9)
    assert (table.loc[["k_l", "k_a", "force_friction"], "rmse"] == 0).all()
    assert "| pitch_deg [deg] |" in (tmp_path / "cmp" / "compare.md").read_text()
    assert "+0.12 |" in (tmp_path / "cmp" / "compare.md").read_text()


def test_json_channels_ingest_like_cdr(tmp_path):
    """The same log with the F/T on a JSON channel (ROS field layout) ingests identically."""
    from mcap.well_known import MessageEncoding, SchemaEncoding
    from mcap.writer import Writer as JsonWriter

    _write_log(tmp_path / "cdr.mcap")
    cdr = ingest([tmp_path / "cdr.mcap"], tmp_path / "cdr")
    # rewrite: odometry/imu/reference via CDR, wrench as JSON
    from vicdata.flight.mcap_io import read_log
    log = read_log(tmp_path / "cdr.mcap")
    with open(tmp_path / "json.mcap", "wb") as f:
        w = JsonWriter(f)
        w.start(profile="", library="test")
        sid = w.register_schema("geometry_msgs/WrenchStamped", SchemaEncoding.JSONSchema,
                                json.dumps({"type": "object"}).encode())
        cid = w.register_channel("/vicdata/wrench", MessageEncoding.JSON, sid)
        for topic, tm in log.topics.items():
            for t_ns, m in zip(tm.log_time, tm.messages):
                if topic == "/vicdata/wrench":
                    body = {"header": {"stamp": {"sec": m.header.stamp.sec, "nanosec": m.header.stamp.nanosec},
                                       "frame_id": "ft_sensor"},
                            "wrench": {"force": {k: getattr(m.wrench.force, k) for k in "xyz"},
                                       "torque": {k: getattr(m.wrench.torque, k) for k in "xyz"}}}
                    w.add_message(cid, log_time=t_ns, data=json.dumps(body).encode(), publish_time=t_ns)
        w.finish()
    # a log of only the JSON wrench lacks odometry: the error says so and lists what it found
    with pytest.raises(LogError, match="topics for \\['odometry', 'imu'\\] not found.*geometry_msgs/WrenchStamped"):
        ingest([tmp_path / "json.mcap"], tmp_path / "j0")
    # merged with the CDR odometry/imu/reference of the same flight, it ingests identically
    _write_log(tmp_path / "cdr_no_ft.mcap", topics={**DEFAULT["topics"], "wrench": "/unused"})
    merged = tmp_path / "merged.mcap"
    _merge_logs([tmp_path / "cdr_no_ft.mcap", tmp_path / "json.mcap"], merged)
    js = ingest([merged], tmp_path / "json")
    a, b = load_dataset(tmp_path / "cdr", "all"), load_dataset(tmp_path / "json", "all")
    np.testing.assert_array_equal(a.numpy("observation.wrench"), b.numpy("observation.wrench"))
    assert js["episodes"][0]["contact_onset_s"] == cdr["episodes"][0]["contact_onset_s"]


def _merge_logs(paths, out):
    """Copy every message of several MCAP files (any encoding) into one file."""
    from mcap.reader import make_reader
    from mcap.writer import Writer as RawWriter

    with open(out, "wb") as f:
        w = RawWriter(f)
        w.start(profile="", library="test")
        for p in paths:
            with open(p, "rb") as src:
                reader = make_reader(src)
                schemas, channels = {}, {}
                for schema, channel, message in reader.iter_messages():
                    if schema.id not in schemas:
                        schemas[schema.id] = w.register_schema(schema.name, schema.encoding, schema.data)
                    if channel.id not in channels:
                        channels[channel.id] = w.register_channel(channel.topic, channel.message_encoding,
                                                                  schemas[schema.id])
                    w.add_message(channels[channel.id], log_time=message.log_time, data=message.data,
                                  publish_time=message.publish_time)
        w.finish()


# -- logs from another rig's conventions ------------------------------------------------------

@pytest.fixture(scope="module")
def rig_b(tmp_path_factory):
    """One log in convention rig-b (wall mocap frame x up / z out, rotated and offset F/T with a
    bias and its own clock, physical gains, a 0.25 s odometry dropout) and its mapping."""
    from vicdata.flight.synth import CONVENTIONS, synth_flights

    out = tmp_path_factory.mktemp("rigb")
    truth = synth_flights(out, count=1, seed=5, duration=8.0, convention="rig-b")[0]
    return out, truth, CONVENTIONS["rig-b"]


def test_rig_b_log_with_its_mapping_recovers_onset_friction_force_and_pitch(rig_b, tmp_path):
    from vicdata.control.rotations import mat_to_euler, quat_to_mat
    from vicdata.features.contact import contact_frame_wrench

    out, truth, conv = rig_b
    mapping = out / "mapping-rig-b.yaml"
    assert "rpy_deg:\n  - 0.0\n  - 90.0" in mapping.read_text().replace("-0.0", "0.0")
    prov = ingest([truth["file"]], tmp_path / "b", mapping)
    log = prov["logs"][0]
    assert log["plausibility"]["failed"] == []
    # the F/T clock (-0.85 s) is undone; the bias is found in the sensor's own axes (a random
    # walk of 0.03 N/sqrt(s) rides on the constant 0.8 / -0.5 / 1.2 N)
    assert log["time"]["wrench"]["clock_offset_s"] == pytest.approx(0.85, abs=0.004)
    np.testing.assert_allclose(log["ft_tare"]["bias_sensor"][:3], conv.ft_bias[:3], atol=0.1)
    np.testing.assert_allclose(log["ft_tare"]["bias_sensor"][3:], conv.ft_bias[3:], atol=0.005)
    ds = load_dataset(tmp_path / "b", "all")
    ep = prov["episodes"][0]
    true_onset = truth["time"][np.argmax(truth["contact_force"] > 0.5)]
    assert abs(ep["contact_onset_time"] - truth["t0"] - true_onset) <= 0.01
    cw = contact_frame_wrench(ds.numpy("observation.wrench"), ds.numpy("observation.quaternion"), 0.005, 0.45)
    t, mu, sliding = steady_slide(truth, ds, ep)
    assert sliding.sum() > 200
    for m in np.unique(mu[sliding]):
        ratio = cw["ratio"][sliding & (mu == m)].mean()
        assert ratio == pytest.approx(m, rel=0.10), (m, ratio)
    f_true = truth_at(truth, t, "contact_force")[sliding].mean()
    assert cw["normal"][sliding].mean() == pytest.approx(f_true, rel=0.05)
    pitch_true = np.rad2deg(mat_to_euler(quat_to_mat(truth_at(truth, t, "quaternion")))[:, 1])
    pitch = np.rad2deg(ds.numpy("observation.attitude_rpy")[:, 1])
    assert abs(pitch[sliding].mean() - pitch_true[sliding].mean()) < 0.3
    # physical gains (N/m, N m/rad) are stored normalised, as the sim stores them
    gains = ds.numpy("observation.gains")
    assert gains.min() > -1e-6 and gains.max() < 1 + 1e-6 and gains[:, 1].max() > 0.3
    # the 0.25 s odometry dropout is flagged
    odo = ds.features["flight.dropout"]["names"].index("odometry")
    assert 20 <= ep["dropout_frames"]["odometry"] <= 30
    assert int(ds.numpy("flight.dropout")[:, odo].sum()) == ep["dropout_frames"]["odometry"]


def test_rig_b_log_with_a_wrong_mount_is_refused_in_one_line_or_forced(rig_b, tmp_path):
    out, truth, conv = rig_b
    text = (out / "mapping-rig-b.yaml").read_text()
    wrong = yaml.safe_load(text)
    wrong["surface_mount"] = {"rpy_deg": [0.0, 0.0, 0.0]}
    (tmp_path / "wrong.yaml").write_text(yaml.safe_dump(wrong))
    res = CliRunner().invoke(app, ["ingest", truth["file"], "--mapping", str(tmp_path / "wrong.yaml"),
                                   "--out", str(tmp_path / "no")])
    assert res.exit_code == 2 and "Traceback" not in res.output, res.output
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and truth["file"] in lines[0] and "surface_mount" in lines[0] and "--force" in lines[0]
    assert not (tmp_path / "no").exists()
    res = CliRunner().invoke(app, ["ingest", truth["file"], "--mapping", str(tmp_path / "wrong.yaml"),
                                   "--out", str(tmp_path / "forced"), "--force"])
    assert res.exit_code == 0, res.output
    stored = json.loads((tmp_path / "forced" / "meta" / "vicdata.json").read_text())["logs"][0]
    assert stored["plausibility"]["forced"] and stored["plausibility"]["failed"]
    assert "written with --force" in stored["warning"]
    # physical gains read as normalised
    wrong = yaml.safe_load(text)
    del wrong["gains_units"]
    (tmp_path / "units.yaml").write_text(yaml.safe_dump(wrong))
    with pytest.raises(LogError) as err:
        ingest([truth["file"]], tmp_path / "u", tmp_path / "units.yaml")
    assert "gains are outside [0, 1]" in str(err.value) and "gains_units: physical" in str(err.value)
    assert len(str(err.value).splitlines()) == 1
    # a sign error: the tool's force on the body read as the body's on the tool
    wrong = yaml.safe_load(text)
    wrong["ft_sign"] = -1
    (tmp_path / "sign.yaml").write_text(yaml.safe_dump(wrong))
    with pytest.raises(LogError) as err:
        ingest([truth["file"]], tmp_path / "s", tmp_path / "sign.yaml")
    assert "normal force is negative" in str(err.value) and "ft_sign" in str(err.value)


def test_ft_bias_is_tared_before_contact_detection(tmp_path):
    """Untared, an F/T bias crosses the contact threshold in free flight; ingest tares it first."""
    import dataclasses

    from vicdata.flight import synth

    biased = dataclasses.replace(synth.CONVENTIONS["vicdata"], name="biased", ft_bias=(0.9, 0.4, -0.6, 0, 0, 0))
    synth.CONVENTIONS["biased"] = biased
    try:
        truth = synth.synth_flights(tmp_path, count=1, seed=5, duration=6.0, convention="biased")[0]
    finally:
        del synth.CONVENTIONS["biased"]
    true_onset = truth["time"][np.argmax(truth["contact_force"] > 0.5)]
    (tmp_path / "none.yaml").write_text("ft_tare: none\n")
    raw = ingest([truth["file"]], tmp_path / "raw", tmp_path / "none.yaml", force=True)
    assert raw["episodes"][0]["contact_onset_time"] - truth["t0"] < 0.5        # "contact" in free flight
    prov = ingest([truth["file"]], tmp_path / "tared")
    assert abs(prov["episodes"][0]["contact_onset_time"] - truth["t0"] - true_onset) <= 0.01
    tare = prov["logs"][0]["ft_tare"]
    np.testing.assert_allclose(tare["bias_sensor"][:3], [0.9, 0.4, -0.6], atol=0.1)
    assert tare["window_s"][1] < true_onset and 0.05 < tare["noise_n"] < 0.2
    assert tare["threshold_n"] == pytest.approx(max(0.5, 4 * tare["noise_n"]))
    # an explicit free-flight window gives the same bias
    (tmp_path / "win.yaml").write_text("ft_tare: {window_s: [0.5, 2.0]}\n")
    win = ingest([truth["file"]], tmp_path / "win", tmp_path / "win.yaml")["logs"][0]["ft_tare"]
    assert win["method"] == "window" and win["window_s"][0] >= 0.5 and win["window_s"][1] <= 2.0
    np.testing.assert_allclose(win["bias_sensor"][:3], tare["bias_sensor"][:3], atol=0.05)


@pytest.mark.parametrize("log", sorted(str(p) for p in Path("datasets").rglob("*.mcap")))
def test_inspect_every_committed_log(log, tmp_path):
    res = CliRunner().invoke(app, ["inspect", log, "--plot", str(tmp_path / "p.png"),
                                   "--suggest", str(tmp_path / "m.yaml")])
    assert res.exit_code == 0, res.output
    assert "/vicdata/wrench" in res.output and "geometry_msgs/WrenchStamped" in res.output
    assert (tmp_path / "p.png").stat().st_size > 10_000
    # the suggestion is a valid mapping that ingests the log as the default layout does
    assert load_mapping(tmp_path / "m.yaml")["topics"] == DEFAULT["topics"]


def test_inspect_reports_rates_offsets_gaps_and_suggests_a_rig_b_mapping(rig_b, tmp_path):
    from vicdata.flight.inspect_log import inspect_log

    out, truth, conv = rig_b
    rep = inspect_log(truth["file"])
    ft = rep["topics"]["/rig/ft_sensor/wrench"]
    assert ft["rate_hz"] == pytest.approx(500, rel=0.02) and ft["frame_ids"] == ["ft_sensor"]
    assert ft["clock_offset_s"] == pytest.approx(0.85, abs=0.004)
    odo = rep["topics"]["/rig/odom"]
    assert odo["gaps"] == 1 and 0.24 <= odo["longest_gap_s"] <= 0.28 and odo["child_frame_ids"] == ["body"]
    assert rep["topics"]["/rig/impedance/gains"]["clock_offset_s"] is None      # no header
    s = rep["suggested"]
    assert s["topics"] == conv.topics and s["gains_units"] == "physical"


def test_camera_topic_is_counted_not_decoded_and_ingest_ignores_it(flights, tmp_path):
    import importlib.util

    spec = importlib.util.spec_from_file_location("bench_ingest", "benchmarks/ingest.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    out, truths = flights
    big = tmp_path / "camera.mcap"
    n = bench.with_images(Path(truths[0]["file"]), big, hz=30.0, width=64, height=48)
    from vicdata.flight.inspect_log import inspect_log

    cam = inspect_log(big)["topics"]["/camera/image_raw"]
    assert cam["type"] == "sensor_msgs/Image" and cam["count"] == n and "frame_ids" not in cam
    plain = ingest([truths[0]["file"]], tmp_path / "plain")
    with_cam = ingest([big], tmp_path / "cam")
    assert [{**e, "log": ""} for e in with_cam["episodes"]] == [{**e, "log": ""} for e in plain["episodes"]]
    a, b = load_dataset(tmp_path / "plain", "all"), load_dataset(tmp_path / "cam", "all")
    np.testing.assert_array_equal(a.numpy("observation.wrench"), b.numpy("observation.wrench"))


def test_replay_the_shipped_export_over_an_ingested_flight(rig_b, tmp_path):
    """The check before a flight test, on a log from another rig (physical gains converted)."""
    from vicdata.deploy.replay import replay

    out, truth, conv = rig_b
    ingest([truth["file"]], tmp_path / "b", out / "mapping-rig-b.yaml")
    res = replay("models/bc-force-all/export", tmp_path / "b", tmp_path / "r")
    row = res["summary"].iloc[0]
    assert res["engine"] == "onnxruntime" and row["frames"] > 500
    # the flight was flown by the teacher: the student's gains follow what was applied (k_l's
    # shape; k_a within 1.5 N m/rad, ~10 % of its range, and its shape). bc-force-all: k_l corr
    # 0.70, k_a MAE 1.12, k_a corr 0.53 (a student on paper6-rough: 0.66 / 1.19 / 0.21, its
    # squared pitch rate held the impact's transient and lifted k_a for ~0.5 s after contact)
    assert row["k_l_corr"] > 0.5 and row["k_a_mae"] < 1.5 and row["k_a_corr"] > 0.4


def test_every_signal_both_sources_write_means_the_same_after_a_round_trip(tmp_path):
    """A sim dataset exported to MCAP and ingested again: every observation both write agrees with
    the sim's within 2 % of its range, the reference velocity (the set point's rate, during the
    press too) included."""
    from vicdata.generate import GenerateConfig, generate

    sim = tmp_path / "sim"
    generate(GenerateConfig(surfaces="train-rock", episodes=2, seed=8, sim={"task": {"duration_s": 6.0}}), sim,
             progress=False)
    export_mcap(sim, [0, 1], tmp_path / "x.mcap")
    (tmp_path / "untared.yaml").write_text("ft_tare: none\n")
    prov = ingest([tmp_path / "x.mcap"], tmp_path / "back", tmp_path / "untared.yaml")
    src, back = load_dataset(sim, "all"), load_dataset(tmp_path / "back", "all")
    common = sorted(c for c in set(src.features) & set(back.features)
                    if c.startswith("observation.") and c not in ("observation.state", "observation.environment_state"))
    assert "observation.reference_velocity" in common and len(common) >= 12, common
    for k in (0, 1):
        a, b = src.episode_slices()[k], back.episode_slices()[k]
        offset = int(round((prov["episodes"][k]["start_time"] - (BASE_TIME + k * 11.0)) * 100))
        n = b.stop - b.start
        for col in common:
            want, got = src.numpy(col)[a][offset:offset + n], back.numpy(col)[b]
            scale = np.maximum(np.abs(want).max(0), 1e-6)
            worst = (np.abs(got - want).max(0) / scale).max()
            assert worst <= 0.02, f"episode {k} {col}: {worst:.3%} of its range"
