"""``vicdata export-mcap``: dataset episodes -> standard ROS 2 messages in an MCAP file or a
rosbag2 directory.

Odometry (pose in the world frame, twist in the body per ROS convention), the raw F/T wrench,
IMU, the reference pose, the applied gains and the wall frame as a pose — the default topic
layout of :mod:`vicdata.flight.mapping`, so an export ingests back with the default mapping.
Schemas carry the ROS 2 type names (``nav_msgs/msg/Odometry``), files the ``ros2`` profile.

Frames (``FRAMES``, changed with ``frames``): every pose's ``header.frame_id`` is the world
frame (``odom``: the wall frame, x into the wall, z up), the odometry's ``child_frame_id`` and
the IMU's frame the body (``base_link``, FLU), the wrench's the F/T sensor (``ft_sensor``, whose
axes are the body's). Header stamps are the frames' times from ``BASE_TIME``, in integer
nanoseconds; log and publish times equal them.
"""
from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
from mcap.reader import make_reader
from mcap_ros2.writer import Writer

from vicdata import outputs
from vicdata.version import __version__
from vicdata.control.rotations import quat_to_mat
from vicdata.data.load import load_dataset
from vicdata.errors import VicdataError
from vicdata.flight import ros_messages as ros
from vicdata.flight.mapping import DATATYPES, DEFAULT
from vicdata.flight.rosbag2 import check_out, write_rosbag2

BASE_TIME = 1_700_000_000.0
"""Epoch of the first exported frame [s] (fixed, so exports are reproducible)."""
EPISODE_GAP = 5.0
"""Idle seconds between exported episodes."""
FRAMES = {"world": "odom", "body": "base_link", "sensor": "ft_sensor"}
"""Frame ids written (REP 105 names): poses in ``world``, the body ``body``, the wrench ``sensor``."""
FORMATS = ("mcap", "rosbag2")


def parse_frames(text: str | None) -> dict:
    """``world=map,body=base_link`` -> FRAMES with those replaced; one line on a bad entry."""
    frames = dict(FRAMES)
    for item in filter(None, (text or "").split(",")):
        key, sep, value = item.partition("=")
        key, value = key.strip(), value.strip()
        if not sep or key not in FRAMES or not value or any(c.isspace() for c in value):
            raise VicdataError(f"--frames {text!r}: expected KEY=FRAME_ID entries with KEY one of "
                               f"{', '.join(FRAMES)} (e.g. world=map,body=base_link), got {item!r}")
        frames[key] = value
    return frames


def export_mcap(dataset, episodes: list[int] | None, out: str | Path, format: str = "mcap",
                max_bag_duration_s: float | None = None, frames: dict | None = None,
                overwrite: bool = False) -> dict:
    """Write the chosen episodes (default: all) of ``dataset`` to ``out`` (an ``.mcap`` file, or
    with ``format="rosbag2"`` a directory as ``ros2 bag record -s mcap`` writes it, split every
    ``max_bag_duration_s``); returns a summary. What is at ``out`` is replaced only with
    ``overwrite`` (a directory only if it is a rosbag2 recording); the output appears whole."""
    if format not in FORMATS:
        raise VicdataError(f"--format {format!r}: expected one of {', '.join(FORMATS)}")
    if max_bag_duration_s is not None and format != "rosbag2":
        raise VicdataError("--max-bag-duration: needs --format rosbag2")
    out = Path(out).resolve()
    if format == "rosbag2":
        check_out(out, overwrite, inputs=[dataset])          # before the work
        with tempfile.TemporaryDirectory(dir=out.parent if out.parent.exists() else None) as tmp:
            single = export_mcap(dataset, episodes, Path(tmp) / "export.mcap", frames=frames)
            bag = write_rosbag2(single["file"], out, max_bag_duration_s, overwrite)
        return {**single, "file": bag["dir"], "files": bag["files"]}
    outputs.check_inputs(out, [dataset])
    if out.is_dir():
        raise VicdataError(f"{out}: is a directory; give a file name (FILE.mcap), or --format rosbag2")
    if out.exists() and not written_by_vicdata(out):
        raise VicdataError(f"--out {out}: is a file vicdata did not write (an MCAP export carries a "
                           f"{MARKER_RECORD!r} metadata record); it is left as it is: choose another --out")
    if out.exists() and not overwrite:
        raise VicdataError(f"--out {out}: holds a vicdata recording already; pass --overwrite to replace it")
    frames = {**FRAMES, **(frames or {})}
    ds = load_dataset(dataset, split="all")
    slices = ds.episode_slices()
    episodes = list(slices) if episodes is None else episodes
    bad = [e for e in episodes if e not in slices]
    if bad:
        raise VicdataError(f"--episodes: {bad} not in {dataset} (episodes 0..{max(slices)})")
    tmp = out.with_name(f".{out.name}.partial")
    try:
        n = _write_episodes(ds, slices, episodes, frames, tmp)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    tmp.replace(out)
    return {"file": out, "episodes": episodes, "messages": n}


MARKER_RECORD = "vicdata"
"""The metadata record that marks an MCAP file as a vicdata export (``kind: recording``)."""


def written_by_vicdata(path: Path) -> bool:
    """Whether ``path`` is an MCAP file vicdata exported (the only kind of file it replaces)."""
    try:
        with open(path, "rb") as f:
            return any(m.name == MARKER_RECORD and m.metadata.get("kind") == "recording"
                       for m in make_reader(f).iter_metadata())
    except Exception:  # noqa: BLE001 - any file that is not a readable MCAP is not one of ours
        return False


def _write_episodes(ds, slices, episodes, frames, path: Path) -> int:
    fps = ds.fps
    topics = DEFAULT["topics"]
    n = 0
    with open(path, "wb") as f:
        w = Writer(f, chunk_size=ros.CHUNK_SIZE)
        schemas = {role: w.register_msgdef(DATATYPES[role], ros.msgdef(DATATYPES[role])) for role in topics}
        w.add_metadata(MARKER_RECORD, {"kind": "recording", "written_by": f"vicdata {__version__}"})
        start_ns = int(BASE_TIME * 1e9)
        period_ns = 1_000_000_000 // fps
        for e in episodes:
            sl = slices[e]
            col = {c: ds.numpy(c)[sl].astype(np.float64) for c in ds.columns if c.startswith("observation.")}
            length = sl.stop - sl.start
            R = quat_to_mat(col["observation.quaternion"])
            v_body = np.einsum("bji,bj->bi", R, col["observation.linear_velocity"])
            for k in range(length):
                ns = start_ns + k * period_ns          # integer nanoseconds: exact stamps
                t = ns
                q = col["observation.quaternion"][k]
                msgs = {
                    "odometry": ros.odometry(t, col["observation.position"][k], q, v_body[k],
                                             col["observation.angular_velocity"][k], frames["world"], frames["body"]),
                    "imu": ros.imu(t, col["observation.imu_gyro"][k], col["observation.imu_accel"][k], q,
                                   frames["body"]),
                    "wrench": ros.wrench(t, col["observation.wrench"][k], frames["sensor"]),
                    "reference": ros.pose_stamped(t, col["observation.reference_position"][k], [1, 0, 0, 0],
                                                  frames["world"]),
                    "gains": ros.float_array(col["observation.gains"][k], ["k_l", "k_a"]),
                }
                if k % fps == 0:
                    msgs["surface"] = ros.pose_stamped(t, [0, 0, 0], [1, 0, 0, 0], frames["world"])
                for role, msg in msgs.items():
                    w.write_message(topics[role], schemas[role], msg, log_time=ns, publish_time=ns)
                    n += 1
            start_ns += length * period_ns + int(EPISODE_GAP * 1e9)
        w.finish()
    return n
