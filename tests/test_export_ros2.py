"""Exports that ROS 2 tools read, checked by an independent reader (rosbags, with its ROS 2
Jazzy typestore): canonical type names, rosbag2 directories with metadata.yaml, frame ids."""
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Reader as Rosbag2Reader
from rosbags.typesys import Stores, get_typestore
from typer.testing import CliRunner

from vicdata.cli import app
from vicdata.data.load import load_dataset
from vicdata.flight.export import BASE_TIME, EPISODE_GAP, export_mcap
from vicdata.flight.ingest import ingest
from vicdata.flight.mapping import DATATYPES, DEFAULT

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
TOPICS = DEFAULT["topics"]


def _read(paths):
    """(topic, msgtype, log time, deserialised message) of every message, with rosbags."""
    with AnyReader([Path(p) for p in paths], default_typestore=TYPESTORE) as r:
        return [(c.topic, c.msgtype, t, r.deserialize(raw, c.msgtype)) for c, t, raw in r.messages()]


def _expected(dataset, episodes, fps=100, duration_frames=500):
    """Per exported frame: (episode, frame index) -> header stamp [ns]."""
    out, start = {}, int(BASE_TIME * 1e9)
    ds = load_dataset(dataset, "all")
    for e in episodes:
        sl = ds.episode_slices()[e]
        for k in range(sl.stop - sl.start):
            out[start + k * (1_000_000_000 // fps)] = sl.start + k
        start += (sl.stop - sl.start) * (1_000_000_000 // fps) + int(EPISODE_GAP * 1e9)
    return ds, out


def _check_messages(messages, ds, frames, ids=("odom", "base_link", "ft_sensor")):
    """Every message equals what vicdata wrote: a few fields per topic, against the dataset."""
    world, body, sensor = ids
    col = {c: ds.numpy(c) for c in ("observation.position", "observation.imu_gyro", "observation.wrench",
                                     "observation.reference_position", "observation.gains",
                                     "observation.quaternion")}
    counts = {}
    for topic, msgtype, t, m in messages:
        role = next(r for r, name in TOPICS.items() if name == topic)
        assert msgtype == DATATYPES[role]
        counts[role] = counts.get(role, 0) + 1
        i = frames[t]
        if role == "gains":
            np.testing.assert_allclose(m.data, col["observation.gains"][i], rtol=1e-6)
            continue
        assert m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec == t
        if role == "odometry":
            assert (m.header.frame_id, m.child_frame_id) == (world, body)
            p = m.pose.pose.position
            np.testing.assert_allclose([p.x, p.y, p.z], col["observation.position"][i], rtol=1e-6)
            q = m.pose.pose.orientation
            np.testing.assert_allclose([q.w, q.x, q.y, q.z], col["observation.quaternion"][i], atol=1e-7)
        elif role == "imu":
            assert m.header.frame_id == body
            g = m.angular_velocity
            np.testing.assert_allclose([g.x, g.y, g.z], col["observation.imu_gyro"][i], rtol=1e-6)
        elif role == "wrench":
            assert m.header.frame_id == sensor
            f = m.wrench.force
            np.testing.assert_allclose([f.x, f.y, f.z], col["observation.wrench"][i][:3], rtol=1e-6)
        elif role == "reference":
            assert m.header.frame_id == world
            p = m.pose.position
            np.testing.assert_allclose([p.x, p.y, p.z], col["observation.reference_position"][i], rtol=1e-6)
        else:                                          # the wall frame, once a second
            assert m.header.frame_id == world and (m.pose.position.x, m.pose.orientation.w) == (0.0, 1.0)
    return counts


def test_every_message_of_a_single_file_export_deserialises_with_rosbags(tiny_dataset, tmp_path):
    res = export_mcap(tiny_dataset, [0, 3], tmp_path / "x.mcap")
    messages = _read([res["file"]])
    assert len(messages) == res["messages"]
    ds, frames = _expected(tiny_dataset, [0, 3])
    counts = _check_messages(messages, ds, frames)
    assert counts == {"odometry": 1000, "imu": 1000, "wrench": 1000, "reference": 1000, "gains": 1000, "surface": 10}
    with open(res["file"], "rb") as f:
        reader = make_reader(f)
        assert reader.get_header().profile == "ros2"
        assert {s.name for s in reader.get_summary().schemas.values()} == set(DATATYPES.values())


def test_a_split_rosbag2_export_reads_back_with_rosbags_and_ingests_like_the_file(tiny_dataset, tmp_path):
    single = export_mcap(tiny_dataset, [0, 3], tmp_path / "x.mcap")
    res = CliRunner().invoke(app, ["export-mcap", str(tiny_dataset), "--episodes", "0,3", "--format", "rosbag2",
                                   "--max-bag-duration", "4", "--out", str(tmp_path / "bag")])
    assert res.exit_code == 0, res.output
    assert "in 4 files" in res.output                  # 5 s + 5 s gap + 5 s at 4 s a file
    files = sorted((tmp_path / "bag").glob("*.mcap"))
    assert [f.name for f in files] == ["bag_0.mcap", "bag_1.mcap", "bag_2.mcap", "bag_3.mcap"]
    ds, frames = _expected(tiny_dataset, [0, 3])
    messages = _read([tmp_path / "bag"])
    _check_messages(messages, ds, frames)
    meta = yaml.safe_load((tmp_path / "bag" / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["version"] == 9 and meta["storage_identifier"] == "mcap"
    assert meta["message_count"] == len(messages) == single["messages"]
    with Rosbag2Reader(tmp_path / "bag") as r:         # rosbags' own reading of metadata.yaml
        assert r.message_count == len(messages)
        by_topic = {c.topic: c.msgcount for c in r.connections}
        assert by_topic == {t: sum(1 for m in messages if m[0] == t) for t in TOPICS.values()}
        assert {c.msgtype for c in r.connections} == set(DATATYPES.values())
        assert all(q.depth == 10 for c in r.connections for q in c.ext.offered_qos_profiles)
    for entry, f in zip(meta["files"], files):
        with open(f, "rb") as stream:
            held = list(make_reader(stream).iter_messages())
        assert entry["path"] == f.name and entry["message_count"] == len(held)
        assert entry["starting_time"]["nanoseconds_since_epoch"] == min(m.log_time for _, _, m in held)
    # ingested back: the same dataset as the single file
    a = ingest([single["file"]], tmp_path / "from-file")
    b = ingest([tmp_path / "bag"], tmp_path / "from-bag")
    assert [e["length"] for e in a["episodes"]] == [e["length"] for e in b["episodes"]]
    da, db = load_dataset(tmp_path / "from-file", "all"), load_dataset(tmp_path / "from-bag", "all")
    for c in da.columns:
        if c.startswith(("observation.", "flight.")):
            np.testing.assert_array_equal(da.numpy(c), db.numpy(c), err_msg=c)


def test_a_15_s_episode_split_every_5_s_gives_3_files_rosbags_accepts(tmp_path):
    from vicdata.generate import GenerateConfig, generate

    generate(GenerateConfig(surfaces="train-rock", episodes=1, seed=8), tmp_path / "sim", progress=False)
    res = CliRunner().invoke(app, ["export-mcap", str(tmp_path / "sim"), "--format", "rosbag2",
                                   "--max-bag-duration", "5", "--out", str(tmp_path / "bag")])
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in (tmp_path / "bag").iterdir()) == [".vicdata-output.json", "bag_0.mcap", "bag_1.mcap", "bag_2.mcap",
                                                                    "metadata.yaml"]
    with Rosbag2Reader(tmp_path / "bag") as r:
        assert r.duration == 14_990_000_000 + 1       # rosbags counts the last nanosecond in
        assert r.message_count == 5 * 1500 + 15
    assert len(_read([tmp_path / "bag"])) == 6 * 1500 - 1500 + 15    # five 100 Hz topics, the wall at 1 Hz
    single = export_mcap(tmp_path / "sim", None, tmp_path / "x.mcap")
    a, b = ingest([single["file"]], tmp_path / "a"), ingest([tmp_path / "bag"], tmp_path / "b")
    assert a["episodes"][0]["length"] == b["episodes"][0]["length"]


def test_frame_ids_are_chosen_with_frames_and_bad_options_are_one_line(tiny_dataset, tmp_path):
    res = CliRunner().invoke(app, ["export-mcap", str(tiny_dataset), "--episodes", "1", "--frames",
                                   "world=map,body=base_link_flu", "--out", str(tmp_path / "f.mcap")])
    assert res.exit_code == 0, res.output
    ds, frames = _expected(tiny_dataset, [1])
    _check_messages(_read([tmp_path / "f.mcap"]), ds, frames, ids=("map", "base_link_flu", "ft_sensor"))
    for args, fragment in ((["--frames", "planet=x"], "--frames 'planet=x': expected KEY=FRAME_ID entries"),
                           (["--format", "bag"], "--format 'bag': expected one of mcap, rosbag2"),
                           (["--max-bag-duration", "5"], "--max-bag-duration: needs --format rosbag2"),
                           (["--format", "rosbag2", "--max-bag-duration", "0"], "must be")):
        out = tmp_path / "no"
        res = CliRunner().invoke(app, ["export-mcap", str(tiny_dataset), *args, "--out", str(out)])
        lines = res.output.strip().splitlines()
        assert res.exit_code == 2 and len(lines) == 1 and fragment in lines[0], res.output
        assert not out.exists() and not list(tmp_path.glob(".no*"))


def test_ingest_reads_both_spellings_of_a_type(tiny_dataset, tmp_path):
    """Logs in the wild name schemas ``nav_msgs/Odometry`` (ROS 1 form) or ``nav_msgs/msg/Odometry``."""
    from mcap.writer import Writer

    src = export_mcap(tiny_dataset, [0], tmp_path / "new.mcap")["file"]
    old = tmp_path / "old.mcap"
    with open(src, "rb") as f, open(old, "wb") as g:
        w = Writer(g)
        w.start(profile="ros2", library="test")
        ids = {}
        for schema, channel, m in make_reader(f).iter_messages(log_time_order=True):
            if channel.topic not in ids:
                name = schema.name.replace("/msg/", "/")
                ids[channel.topic] = w.register_channel(channel.topic, "cdr",
                                                        w.register_schema(name, schema.encoding, schema.data))
            w.add_message(ids[channel.topic], m.log_time, m.data, m.publish_time)
        w.finish()
    with open(old, "rb") as f:
        assert "nav_msgs/Odometry" in {s.name for s in make_reader(f).get_summary().schemas.values()}
    a, b = ingest([src], tmp_path / "a"), ingest([old], tmp_path / "b")
    da, db = load_dataset(tmp_path / "a", "all"), load_dataset(tmp_path / "b", "all")
    np.testing.assert_array_equal(da.numpy("observation.wrench"), db.numpy("observation.wrench"))
    assert a["episodes"][0]["length"] == b["episodes"][0]["length"]
