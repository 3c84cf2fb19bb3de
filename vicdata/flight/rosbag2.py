"""Writing rosbag2 recordings as ``ros2 bag record -s mcap`` does: a directory with
``metadata.yaml`` (version 9) and ``NAME_0.mcap``, ``NAME_1.mcap``... (``max_bag_duration_s``
splits them; each file registers its own schemas and channels, in the order they first appear
in it, so channel ids differ between files, as in a recorded bag).

The messages are copied byte for byte from one MCAP file written with the ``ros2`` profile
(``vicdata export-mcap`` or ``synth-flights``), so a directory and its single-file copy hold
the same messages.
"""
from __future__ import annotations

import copy
import shutil
from pathlib import Path

import yaml
from mcap.reader import make_reader
from mcap.well_known import Profile
from mcap.writer import CompressionType, Writer

from vicdata.errors import VicdataError
from vicdata.flight.recording import METADATA
from vicdata.flight.ros_messages import CHUNK_SIZE, ros2_type

QOS = [{"history": "keep_last", "depth": 10, "reliability": "reliable", "durability": "volatile",
        "deadline": {"sec": 0, "nsec": 0}, "lifespan": {"sec": 0, "nsec": 0}, "liveliness": "automatic",
        "liveliness_lease_duration": {"sec": 0, "nsec": 0}, "avoid_ros_namespace_conventions": False}]
"""The QoS profile recorded for every topic (a default ``rclcpp`` publisher's: keep last 10,
reliable, volatile)."""


QOS_TEXT = yaml.safe_dump(QOS, sort_keys=False).strip()
"""The same profile as a channel's ``offered_qos_profiles`` metadata (rosbag2's MCAP storage)."""


def _ns(t: int) -> dict:
    return {"nanoseconds_since_epoch": int(t)}


def write_rosbag2(source: str | Path, out: str | Path, max_bag_duration_s: float | None = None) -> dict:
    """Copy the messages of the MCAP file ``source`` into the rosbag2 directory ``out`` (written
    beside it and moved into place whole); returns ``{"dir", "files", "messages"}``."""
    source, out = Path(source), Path(out)
    if max_bag_duration_s is not None and not max_bag_duration_s > 0:
        raise VicdataError(f"--max-bag-duration {max_bag_duration_s}: must be > 0 seconds")
    tmp = out.with_name(f".{out.name}.partial")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    files: list[dict] = []
    topics: dict[str, dict] = {}
    state = {"writer": None, "stream": None, "index": -1, "ids": {}, "schemas": {}}

    def close():
        if state["writer"] is not None:
            state["writer"].finish()
            state["stream"].close()

    def open_file(index: int):
        close()
        name = f"{out.name}_{index}.mcap"
        state["stream"] = open(tmp / name, "wb")
        state["writer"] = Writer(state["stream"], chunk_size=CHUNK_SIZE, compression=CompressionType.ZSTD)
        state["writer"].start(profile=Profile.ROS2, library="vicdata")
        state.update(index=index, ids={}, schemas={})
        files.append({"path": name, "starting_time": None, "duration": None, "message_count": 0, "_last": None})

    start = None
    total = 0
    with open(source, "rb") as f:
        for schema, channel, message in make_reader(f).iter_messages(log_time_order=True):
            t = message.log_time
            start = t if start is None else start
            index = int((t - start) // int(max_bag_duration_s * 1e9)) if max_bag_duration_s else 0
            if index != state["index"]:
                open_file(index)
            w = state["writer"]
            if schema.id not in state["schemas"]:
                state["schemas"][schema.id] = w.register_schema(ros2_type(schema.name), schema.encoding, schema.data)
            if channel.id not in state["ids"]:
                meta = {"offered_qos_profiles": QOS_TEXT, **(channel.metadata or {})}
                state["ids"][channel.id] = w.register_channel(channel.topic, channel.message_encoding,
                                                              state["schemas"][schema.id], meta)
            w.add_message(state["ids"][channel.id], t, message.data, message.publish_time, message.sequence)
            entry = files[-1]
            entry["starting_time"] = t if entry["starting_time"] is None else entry["starting_time"]
            entry["_last"], entry["message_count"] = t, entry["message_count"] + 1
            topic = topics.setdefault(channel.topic, {"type": ros2_type(schema.name), "count": 0,
                                                      "format": channel.message_encoding})
            topic["count"] += 1
            total += 1
    close()
    if start is None:
        shutil.rmtree(tmp)
        raise VicdataError(f"{source}: holds no message to write")
    end = max(e["_last"] for e in files)
    info = {
        "version": 9, "storage_identifier": "mcap",
        "duration": {"nanoseconds": int(end - start)}, "starting_time": _ns(start), "message_count": total,
        "topics_with_message_count": [
            {"topic_metadata": {"name": name, "type": t["type"], "serialization_format": t["format"],
                                "offered_qos_profiles": copy.deepcopy(QOS), "type_description_hash": ""},
             "message_count": t["count"]} for name, t in topics.items()],
        "compression_format": "", "compression_mode": "",
        "relative_file_paths": [e["path"] for e in files],
        "files": [{"path": e["path"], "starting_time": _ns(e["starting_time"]),
                   "duration": {"nanoseconds": int(e["_last"] - e["starting_time"])},
                   "message_count": e["message_count"]} for e in files],
        "custom_data": None, "ros_distro": "",
    }
    (tmp / METADATA).write_text(yaml.safe_dump({"rosbag2_bagfile_information": info}, sort_keys=False))
    if out.exists():
        shutil.rmtree(out) if out.is_dir() else out.unlink()
    tmp.replace(out)
    return {"dir": out, "files": [out / e["path"] for e in files], "messages": total}
