"""Flight recordings as ROS 2 users record them: rosbag2 directories and split files, PX4's
NED/FRD frames, any tool geometry, rigs that log no gains, F/T dropouts inside a slide,
topics of unknown types."""
import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap.writer import Writer
from typer.testing import CliRunner

from conftest import steady_slide, truth_at

from vicdata.cli import app
from vicdata.data.load import load_dataset
from vicdata.features.contact import contact_frame_wrench
from vicdata.flight.ingest import ingest
from vicdata.flight.mcap_io import LogError
from vicdata.flight.rosbag2 import write_rosbag2
from vicdata.flight.synth import CONVENTIONS, FlightModel, synth_flights

PX4 = CONVENTIONS["px4"]
TWIN = dataclasses.replace(PX4, name="px4-enu", world_frame="enu", body_frame="flu", frame_ids=("world", "body"))
"""The same rig publishing in ENU/FLU: the same motion, sensors and noise draws."""


@pytest.fixture(scope="module")
def px4(tmp_path_factory):
    out = tmp_path_factory.mktemp("px4")
    ned = synth_flights(out / "ned", count=1, seed=5, duration=8.0, convention=PX4)[0]
    enu = synth_flights(out / "enu", count=1, seed=5, duration=8.0, convention=TWIN)[0]
    return out, ned, enu


@pytest.fixture(scope="module")
def plain(tmp_path_factory):
    """A default-layout log with a 1 kHz F/T stream (one slide)."""
    out = tmp_path_factory.mktemp("plain")
    model = FlightModel(rates_hz={**FlightModel().rates_hz, "wrench": 1000})
    return out, synth_flights(out, count=1, seed=2, duration=8.0, model=model)[0]


def _columns(path):
    ds = load_dataset(path, "all")
    return ds, {c: ds.numpy(c) for c in ds.columns if c.startswith(("observation.", "flight."))}


def _same_signals(a, b, exact=True):
    (da, ca), (db, cb) = _columns(a), _columns(b)
    assert sorted(ca) == sorted(cb)
    assert da.episode_slices() == db.episode_slices()
    for c in ca:
        if c == "observation.quaternion":            # q and -q are one rotation
            dots = np.abs((ca[c] * cb[c]).sum(1))
            np.testing.assert_allclose(dots, 1.0, atol=1e-6, err_msg=c)
        elif exact:
            np.testing.assert_array_equal(ca[c], cb[c], err_msg=c)
        else:
            np.testing.assert_allclose(ca[c], cb[c], rtol=1e-9, atol=1e-9, err_msg=c)


def _rewrite(src, dst, keep=lambda channel, message: True, extra=()):
    """Copy an MCAP file's messages, dropping those ``keep`` refuses and adding ``extra``
    (topic, schema name, schema text, log times, data)."""
    with open(src, "rb") as f, open(dst, "wb") as g:
        w = Writer(g)
        w.start(profile="ros2", library="test")
        schemas, channels = {}, {}
        for topic, name, text, times, data in extra:
            sid = w.register_schema(name, "ros2msg", text.encode())
            cid = w.register_channel(topic, "cdr", sid)
            for t in times:
                w.add_message(cid, t, data, t)
        for schema, channel, message in make_reader(f).iter_messages(log_time_order=True):
            if not keep(channel, message):
                continue
            if schema.id not in schemas:
                schemas[schema.id] = w.register_schema(schema.name, schema.encoding, schema.data)
            if channel.id not in channels:
                channels[channel.id] = w.register_channel(channel.topic, channel.message_encoding, schemas[schema.id])
            w.add_message(channels[channel.id], message.log_time, message.data, message.publish_time)
        w.finish()
    return dst


def _contact_window(prov):
    """Log times [ns] of the first episode's contact: onset to end."""
    ep = prov["episodes"][0]
    onset = ep["contact_onset_time"]
    end = ep["start_time"] + ep["length"] / 100.0
    return int(onset * 1e9), int(end * 1e9)


# -- rosbag2 directories and split files -----------------------------------------------------

def test_a_rosbag2_directory_split_mid_slide_ingests_like_its_single_file(plain, tmp_path):
    out, truth = plain
    single = ingest([truth["file"]], tmp_path / "single")
    onset, end = _contact_window(single)
    bag = write_rosbag2(truth["file"], tmp_path / "bag", max_bag_duration_s=3.0)
    assert [p.name for p in bag["files"]] == ["bag_0.mcap", "bag_1.mcap", "bag_2.mcap"]
    starts = [min(m.log_time for _, _, m in make_reader(open(p, "rb")).iter_messages()) for p in bag["files"]]
    assert any(onset < s < end for s in starts), "a split falls inside the slide"
    ids = [{c.topic: c.id for c in make_reader(open(p, "rb")).get_summary().channels.values()} for p in bag["files"]]
    assert any(ids[0][t] != ids[1][t] for t in ids[0]), "channel ids differ between the files"
    joined = ingest([tmp_path / "bag"], tmp_path / "joined")
    _same_signals(tmp_path / "single", tmp_path / "joined")
    assert len(joined["episodes"]) == len(single["episodes"]) == 1
    files = joined["logs"][0]["files"]
    assert [Path(f["path"]).name for f in files] == ["bag_0.mcap", "bag_1.mcap", "bag_2.mcap"]
    assert all(len(f["sha256"]) == 64 and f["messages"] > 0 for f in files)
    meta = yaml.safe_load((tmp_path / "bag" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert sum(f["messages"] for f in files) == meta["message_count"] == single["logs"][0]["messages"]
    # the split files named on the command line are the same recording
    ingest(sorted((tmp_path / "bag").glob("*.mcap")), tmp_path / "files")
    _same_signals(tmp_path / "single", tmp_path / "files")


def test_inspect_lists_a_recordings_files_and_counts(plain, tmp_path):
    out, truth = plain
    write_rosbag2(truth["file"], tmp_path / "bag", max_bag_duration_s=4.0)
    res = CliRunner().invoke(app, ["inspect", str(tmp_path / "bag")])
    assert res.exit_code == 0, res.output
    assert "file bag_0.mcap:" in res.output and "file bag_1.mcap:" in res.output
    assert "/vicdata/wrench" in res.output and "count mismatch" not in res.output


def _bad(args, tmp_path, fragment):
    res = CliRunner().invoke(app, args)
    lines = res.output.strip().splitlines()
    assert res.exit_code == 2 and len(lines) == 1 and "Traceback" not in res.output, res.output
    assert fragment in lines[0], lines[0]
    assert not (tmp_path / "out").exists() and not list(tmp_path.glob(".out*"))
    return lines[0]


def test_bad_recordings_are_one_line_and_write_nothing(plain, px4, tmp_path):
    out, truth = plain
    bag = write_rosbag2(truth["file"], tmp_path / "bag", max_bag_duration_s=3.0)
    ingest_to = ["--out", str(tmp_path / "out")]
    # a directory without metadata.yaml
    (tmp_path / "nometa").mkdir()
    (tmp_path / "nometa" / "a_0.mcap").write_bytes(bag["files"][0].read_bytes())
    line = _bad(["ingest", str(tmp_path / "nometa"), *ingest_to], tmp_path, "a directory without metadata.yaml")
    assert "ros2 bag reindex" in line and "a_0.mcap" in line
    # a recording compressed file by file
    meta = (tmp_path / "bag" / "metadata.yaml").read_text()
    (tmp_path / "bag" / "metadata.yaml").write_text(meta.replace("compression_mode: ''", "compression_mode: FILE"))
    _bad(["ingest", str(tmp_path / "bag"), *ingest_to], tmp_path, "compression_mode FILE")
    (tmp_path / "bag" / "metadata.yaml").write_text(meta.replace("compression_mode: ''", "compression_mode: message"))
    _bad(["ingest", str(tmp_path / "bag"), *ingest_to], tmp_path, "compression_mode MESSAGE")
    (tmp_path / "bag" / "metadata.yaml").write_text(meta)
    # metadata.yaml naming a missing file
    bag["files"][2].rename(tmp_path / "elsewhere.mcap")
    _bad(["ingest", str(tmp_path / "bag"), *ingest_to], tmp_path, "names bag_2.mcap, which is missing")
    # a file shorter than metadata.yaml says (another file under its name)
    (tmp_path / "elsewhere.mcap").rename(bag["files"][2])
    short = _rewrite(bag["files"][2], tmp_path / "short.mcap", keep=lambda c, m: c.topic != "/vicdata/imu")
    short.replace(bag["files"][2])
    _bad(["ingest", str(tmp_path / "bag"), *ingest_to], tmp_path, "bag_2.mcap holds")
    # two files of different recordings named as one recording's splits
    (tmp_path / "two").mkdir()
    (tmp_path / "two" / "r_0.mcap").write_bytes(Path(truth["file"]).read_bytes())
    (tmp_path / "two" / "r_1.mcap").write_bytes(Path(px4[1]["file"]).read_bytes())
    _bad(["ingest", str(tmp_path / "two" / "r_0.mcap"), str(tmp_path / "two" / "r_1.mcap"), *ingest_to], tmp_path,
         "not files of one recording")
    # an unknown body_frame
    mapping = tmp_path / "m.yaml"
    mapping.write_text("body_frame: nwu\n")
    _bad(["ingest", truth["file"], "--mapping", str(mapping), *ingest_to], tmp_path,
         f"{mapping}: body_frame: expected one of ['flu', 'frd'], got 'nwu'")


# -- PX4 frames ------------------------------------------------------------------------------

def test_an_ned_frd_log_gives_the_wall_frame_signals_of_its_enu_flu_twin(px4, tmp_path):
    out, ned, enu = px4
    a = ingest([ned["file"]], tmp_path / "ned", out / "ned" / "mapping-px4.yaml")
    b = ingest([enu["file"]], tmp_path / "enu", out / "enu" / "mapping-px4-enu.yaml")
    assert a["logs"][0]["plausibility"]["failed"] == [] == b["logs"][0]["plausibility"]["failed"]
    _same_signals(tmp_path / "ned", tmp_path / "enu", exact=False)


def test_an_frd_body_read_as_flu_is_refused_naming_body_frame_or_forced(px4, tmp_path):
    out, ned, _ = px4
    mapping = yaml.safe_load((out / "ned" / "mapping-px4.yaml").read_text())
    mapping.pop("body_frame")
    path = tmp_path / "m.yaml"
    path.write_text(yaml.safe_dump(mapping))
    with pytest.raises(LogError) as err:
        ingest([ned["file"]], tmp_path / "no", path)
    text = str(err.value)
    assert "\n" not in text and "the IMU reads -9.8" in text and "check body_frame: frd" in text
    assert not (tmp_path / "no").exists()
    prov = ingest([ned["file"]], tmp_path / "forced", path, force=True)
    assert "imu_gravity" in prov["logs"][0]["plausibility"]["failed"] and prov["logs"][0]["plausibility"]["forced"]


def test_inspect_suggests_the_px4_frames_from_frame_ids_and_gravity(px4, tmp_path):
    out, ned, enu = px4
    res = CliRunner().invoke(app, ["inspect", ned["file"], "--suggest", str(tmp_path / "s.yaml")])
    assert res.exit_code == 0, res.output
    suggested = yaml.safe_load((tmp_path / "s.yaml").read_text())
    assert suggested["body_frame"] == "frd" and suggested["world_frame"] == "ned"
    assert "odom_ned" in res.output and "base_link_frd" in res.output
    res = CliRunner().invoke(app, ["inspect", enu["file"], "--suggest", str(tmp_path / "t.yaml")])
    suggested = yaml.safe_load((tmp_path / "t.yaml").read_text())
    assert "body_frame" not in suggested and "world_frame" not in suggested


# -- tool geometry ---------------------------------------------------------------------------

def test_a_tip_off_the_sensor_axis_gives_the_true_normal_force_and_friction_ratio(px4, tmp_path):
    """PX4's sensor is pitched 90 deg and offset: the pole leaves it along its -x axis. With the
    mount and the tip given, the normal force and the friction ratio are those of the same rig
    with its sensor on the pole's axis (to float rounding) and the true ones (within what the
    flight-like model's F/T bias drift allows); a tip on the sensor's axis, or one inside the
    vehicle, is refused naming tool.tip."""
    out, ned, _ = px4
    on_axis = dataclasses.replace(PX4, name="on-axis", ft_rpy_deg=(0.0, 0.0, 0.0), ft_translation=(0.0, 0.0, 0.0))
    twin = synth_flights(tmp_path / "axis", count=1, seed=5, duration=8.0, convention=on_axis)[0]
    mapping = yaml.safe_load((out / "ned" / "mapping-px4.yaml").read_text())
    good = tmp_path / "good.yaml"
    good.write_text(yaml.safe_dump({**mapping, "tool": {"tip": [0.6, 0.0, 0.0]}}))
    prov = ingest([ned["file"]], tmp_path / "ok", good)
    ingest([twin["file"]], tmp_path / "axis-ds", tmp_path / "axis" / "mapping-on-axis.yaml")
    checks = prov["logs"][0]["plausibility"]["checks"]
    assert checks["tip_distance"]["ok"] and checks["tip_distance"]["value"] < 0.005
    ds, ref = load_dataset(tmp_path / "ok", "all"), load_dataset(tmp_path / "axis-ds", "all")
    cw = contact_frame_wrench(ds.numpy("observation.wrench"), ds.numpy("observation.quaternion"), 0.005, 0.45)
    cr = contact_frame_wrench(ref.numpy("observation.wrench"), ref.numpy("observation.quaternion"), 0.005, 0.45)
    t, mu, sliding = steady_slide(ned, ds, prov["episodes"][0])
    assert sliding.sum() > 200
    np.testing.assert_allclose(cw["normal"], cr["normal"], atol=2e-5)
    np.testing.assert_allclose(cw["ratio"][sliding], cr["ratio"][sliding], atol=2e-5)
    assert cw["normal"][sliding].mean() == pytest.approx(truth_at(ned, t, "contact_force")[sliding].mean(), rel=0.05)
    for m in np.unique(mu[sliding]):
        assert cw["ratio"][sliding & (mu == m)].mean() == pytest.approx(m, rel=0.08), m
    tip = ds.numpy("observation.tip_position")
    np.testing.assert_allclose(-tip[sliding, 0], 0.02, atol=0.004)        # the ball touches the wall plane x = 0
    for tip_given, fragment in (([0.0, 0.0, -0.6], "the tip is more than 5 cm from the wall plane"),
                                ([0.05, 0.0, 0.0], "inside the vehicle")):
        bad = tmp_path / "bad.yaml"
        bad.write_text(yaml.safe_dump({**mapping, "tool": {"tip": tip_given}}))
        with pytest.raises(LogError, match="tool.tip") as err:
            ingest([ned["file"]], tmp_path / "no", bad)
        assert fragment in str(err.value) and "\n" not in str(err.value)
        assert not (tmp_path / "no").exists()


# -- gains, slides, dropouts, unknown topics --------------------------------------------------

def test_a_rig_that_logs_no_gains_stores_its_constant_gains_in_every_frame(tmp_path):
    conv = dataclasses.replace(CONVENTIONS["vicdata"], name="fixed", log_gains=False)
    truth = synth_flights(tmp_path / "logs", count=1, seed=4, duration=6.0, policy="constant:0.25,0.75",
                          convention=conv)[0]
    mapping = tmp_path / "m.yaml"
    mapping.write_text("gains_constant: [52.5, 20.5]\ngains_units: physical\n")
    prov = ingest([truth["file"]], tmp_path / "ds", mapping)
    gains = load_dataset(tmp_path / "ds", "all").numpy("observation.gains")
    np.testing.assert_allclose(gains, np.tile([0.25, 0.75], (len(gains), 1)), atol=1e-6)
    assert prov["mapping"]["gains_constant"] == [52.5, 20.5] and "gains" in prov["logs"][0]["absent_roles"]
    # without the key the dataset has no gains; with it and a gains topic in the log: one line
    ingest([truth["file"]], tmp_path / "none")
    assert "observation.gains" not in load_dataset(tmp_path / "none", "all").columns
    logged = synth_flights(tmp_path / "logged", count=1, seed=4, duration=6.0)[0]
    with pytest.raises(LogError, match="holds gains on /vicdata/gains and the mapping gives gains_constant"):
        ingest([logged["file"]], tmp_path / "both", mapping)


def test_two_slides_in_one_log_are_two_episodes(plain, tmp_path):
    """Two slides, 5 s apart, in one file (and in a rosbag2 directory of it)."""
    out, truth = plain
    with open(truth["file"], "rb") as f:
        msgs = list(make_reader(f).iter_messages(log_time_order=True))
    span = msgs[-1][2].log_time - msgs[0][2].log_time + 5_000_000_000
    both = tmp_path / "two.mcap"
    with open(both, "wb") as g:
        w = Writer(g)
        w.start(profile="ros2", library="test")
        ids = {}
        for shift in (0, span):
            for schema, channel, m in msgs:
                if channel.topic not in ids:
                    sid = w.register_schema(schema.name, schema.encoding, schema.data)
                    ids[channel.topic] = w.register_channel(channel.topic, channel.message_encoding, sid)
                data = m.data
                w.add_message(ids[channel.topic], m.log_time + shift, data, m.publish_time + shift)
        w.finish()
    mapping = tmp_path / "m.yaml"
    mapping.write_text("time: log\n")                 # the copied headers keep the first slide's stamps
    prov = ingest([both], tmp_path / "ds", mapping)
    assert len(prov["episodes"]) == 2
    gap = prov["episodes"][1]["contact_onset_time"] - prov["episodes"][0]["contact_onset_time"]
    assert gap == pytest.approx(span * 1e-9, abs=0.02)
    write_rosbag2(both, tmp_path / "bag", max_bag_duration_s=5.0)
    assert len(ingest([tmp_path / "bag"], tmp_path / "bagds", mapping)["episodes"]) == 2


def test_an_ft_dropout_inside_a_slide_is_flagged_and_the_slide_kept_whole(plain, tmp_path):
    out, truth = plain
    intact = ingest([truth["file"]], tmp_path / "intact")
    onset, end = _contact_window(intact)
    assert end - onset > 2_000_000_000
    a = onset + (end - onset) // 2 - 200_000_000
    b = a + 400_000_000                                 # 0.4 s of the 1 kHz F/T stream lost mid-slide
    cut = _rewrite(truth["file"], tmp_path / "cut.mcap",
                   keep=lambda c, m: not (c.topic == "/vicdata/wrench" and a <= m.log_time < b))
    prov = ingest([cut], tmp_path / "cut")
    assert len(prov["episodes"]) == len(intact["episodes"]) == 1
    ep, ep0 = prov["episodes"][0], intact["episodes"][0]
    assert ep["contact_onset_time"] == pytest.approx(ep0["contact_onset_time"], abs=0.011)
    assert abs(ep["length"] - ep0["length"]) <= 1
    assert 38 <= ep["dropout_frames"]["wrench"] <= 42
    ds = load_dataset(tmp_path / "cut", "all")
    col = ds.features["flight.dropout"]["names"].index("wrench")
    flagged = np.flatnonzero(ds.numpy("flight.dropout")[:, col])
    t = ep["start_time"] + flagged / 100.0
    assert (t >= a * 1e-9 - 0.011).all() and (t <= b * 1e-9 + 0.011).all()


ROSOUT = ("builtin_interfaces/Time stamp\nuint8 level\nstring name\nstring msg\nstring file\n"
          "string function\nuint32 line")


def test_a_topic_of_an_unknown_type_is_ignored_by_ingest_and_listed_by_inspect(plain, tmp_path):
    out, truth = plain
    start = min(m.log_time for _, _, m in make_reader(open(truth["file"], "rb")).iter_messages())
    log = _rewrite(truth["file"], tmp_path / "rosout.mcap",
                   extra=[("/rosout", "rcl_interfaces/msg/Log", ROSOUT,
                           [start + k * 100_000_000 for k in range(50)], b"\x00\x01\x00\x00" + b"\x00" * 40)])
    prov = ingest([log], tmp_path / "ds")
    assert prov["logs"][0]["other_topics"] == ["/rosout"]
    _same_signals(tmp_path / "ds", ingest([truth["file"]], tmp_path / "plain") and tmp_path / "plain")
    res = CliRunner().invoke(app, ["inspect", str(log)])
    assert res.exit_code == 0, res.output
    row = next(line for line in res.output.splitlines() if line.strip().startswith("/rosout"))
    assert "rcl_interfaces/msg/Log" in row and " 50 " in row
    assert "/rosout" not in yaml.safe_load(res.output[res.output.index("# suggested"):]).get("topics", {}).values()


def test_wall_frame_signals_come_from_the_surface_pose_not_from_the_worlds_up(tmp_path):
    """A motion-capture world pitched 15 deg (its z is not up) gives the wall-frame signals of
    the level one: with a surface pose, nothing reads the world's up. The tool's weight is removed
    as if the wall frame's z were up, so a wall that is itself tilted by theta is off by at most
    m g sin(theta) in the normal force (1.3 mN for 5 g at 15 deg)."""
    level = CONVENTIONS["vicdata"]
    pitched = dataclasses.replace(level, name="pitched", world_pitch_deg=15.0)
    a = synth_flights(tmp_path / "level", count=1, seed=7, duration=6.0, convention=level)[0]
    b = synth_flights(tmp_path / "pitched", count=1, seed=7, duration=6.0, convention=pitched)[0]
    ingest([a["file"]], tmp_path / "a")
    ingest([b["file"]], tmp_path / "b", tmp_path / "pitched" / "mapping-pitched.yaml")
    (_, ca), (_, cb) = _columns(tmp_path / "a"), _columns(tmp_path / "b")
    for c, atol in (("observation.position", 1.5e-3), ("observation.tip_position", 1.5e-3),   # mocap noise is
                    ("observation.attitude_rpy", 2e-5), ("observation.wrench", 2e-5),         # drawn in the world
                    ("observation.reference_position", 2e-5), ("observation.gains", 2e-5)):
        np.testing.assert_allclose(ca[c], cb[c], atol=atol, err_msg=c)


def test_a_world_frame_twist_gives_the_body_rates_and_world_velocity_of_a_body_twist():
    """``twist_frame: world``: the odometry's linear and angular velocity in the world frame;
    stored as simulated datasets store them (linear in the wall frame, angular in the body)."""
    from vicdata.control.rotations import euler_to_quat, quat_to_mat
    from vicdata.flight.ingest import resample
    from vicdata.flight.mapping import load_mapping
    from vicdata.flight.timeseries import Series

    rng = np.random.default_rng(0)
    t = np.arange(200) / 100.0
    q = euler_to_quat(np.c_[0.1 * np.sin(t), 0.2 * np.cos(t), 0.3 * t])
    R = quat_to_mat(q)
    v_b, w_b = rng.normal(size=(200, 3)), rng.normal(size=(200, 3))
    v_w, w_w = np.einsum("bij,bj->bi", R, v_b), np.einsum("bij,bj->bi", R, w_b)
    common = {"imu": Series(t, rng.normal(size=(200, 6))), "wrench": Series(t, rng.normal(size=(200, 6)))}
    out = {}
    for frame, (v, w) in (("body", (v_b, w_b)), ("world", (v_w, w_w))):
        mapping = {**load_mapping(), "twist_frame": frame}
        odo = Series(t, np.c_[np.ones((200, 3)), q, v, w])
        out[frame] = resample({"odometry": odo, **common}, mapping)[1]
    for key in ("linear_velocity", "angular_velocity"):
        np.testing.assert_allclose(out["world"][key], out["body"][key], atol=1e-12, err_msg=key)


def test_what_names_a_recording(plain, px4, tmp_path):
    """Numbered names other than rosbag2's NAME_0, NAME_1... are recordings of their own; an
    empty split file is harmless; a file named twice is one line."""
    from vicdata.flight.recording import recordings

    out, truth = plain
    for name in ("flight_1.mcap", "flight_2.mcap", "run_2024_05_01.mcap"):
        (tmp_path / name).write_bytes(Path(truth["file"]).read_bytes())
    recs = recordings([tmp_path / "flight_1.mcap", tmp_path / "flight_2.mcap", tmp_path / "run_2024_05_01.mcap"])
    assert [len(r.files) for r in recs] == [1, 1, 1]
    bag = write_rosbag2(truth["file"], tmp_path / "bag", max_bag_duration_s=3.0)
    for args in ([tmp_path / "bag", tmp_path / "bag"], [tmp_path / "bag", bag["files"][1]],
                 [truth["file"], truth["file"]]):
        with pytest.raises(LogError, match="given twice"):
            recordings(args)
    # an empty file among the splits, and ingest of "." names the recording by its directory
    empty = bag["files"][0].with_name("bag_3.mcap")
    with open(empty, "wb") as f:
        w = Writer(f)
        w.start(profile="ros2", library="test")
        w.finish()
    prov = ingest([*bag["files"], empty], tmp_path / "with-empty")
    assert len(prov["episodes"]) == 1 and prov["logs"][0]["files"][-1]["messages"] == 0
    import os
    cwd = os.getcwd()
    try:
        os.chdir(tmp_path / "bag")
        prov = ingest(["."], tmp_path / "dot")
    finally:
        os.chdir(cwd)
    assert prov["episodes"][0]["log"] == "bag" and prov["logs"][0]["name"] == "bag"


def test_a_damaged_middle_split_file_is_salvaged(plain, tmp_path):
    out, truth = plain
    bag = write_rosbag2(truth["file"], tmp_path / "bag", max_bag_duration_s=3.0)
    middle = bag["files"][1]
    middle.write_bytes(middle.read_bytes()[: middle.stat().st_size // 2])
    with pytest.raises(LogError, match="damaged at byte .*pass --salvage"):
        ingest(bag["files"], tmp_path / "no")
    for paths in (bag["files"], [tmp_path / "bag"]):        # the files, and the directory (its counts)
        prov = ingest(paths, tmp_path / f"salvaged{len(paths)}", salvage=True)
        assert "bag_1.mcap damaged at byte" in prov["logs"][0]["salvaged"]["where"]


def test_an_export_replaces_only_a_recording_and_only_with_overwrite(tiny_dataset, tmp_path):
    from vicdata.errors import VicdataError
    from vicdata.flight.export import export_mcap

    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep me")
    for overwrite in (False, True):                  # a folder vicdata did not write is never replaced
        with pytest.raises(VicdataError, match="holds files vicdata did not write"):
            export_mcap(tiny_dataset, [0], mine, format="rosbag2", overwrite=overwrite)
    assert [p.name for p in mine.iterdir()] == ["notes.txt"]
    export_mcap(tiny_dataset, [0, 1], tmp_path / "bag", format="rosbag2", max_bag_duration_s=1.0)
    names = sorted((p.name for p in (tmp_path / "bag").glob("*.mcap")), key=lambda n: int(n[4:-5]))
    assert names == [f"bag_{k}.mcap" for k in range(len(names))] and len(names) == 10   # 5 s each, 5 s apart
    export_mcap(tiny_dataset, [0], tmp_path / "bag", format="rosbag2", overwrite=True)
    assert sorted(p.name for p in (tmp_path / "bag").iterdir()) == [".vicdata-output.json", "bag_0.mcap",
                                                                     "metadata.yaml"]
    export_mcap(tiny_dataset, [0], tmp_path / "x.mcap")
    with pytest.raises(VicdataError, match="pass --overwrite"):
        export_mcap(tiny_dataset, [0], tmp_path / "x.mcap")
    assert not list(tmp_path.glob(".*partial"))
