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

from vicdata import outputs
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


class _SplitWriter:
    """The ``.mcap`` files of one recording, one open at a time: ``NAME_0.mcap``, ``NAME_1.mcap``...
    Each registers the schemas and channels of the messages it holds, as they first appear."""

    def __init__(self, directory: Path, name: str):
        self.directory, self.name = directory, name
        self.files: list[dict] = []
        self.stream = self.writer = None

    def start(self) -> None:
        self.close()
        path = f"{self.name}_{len(self.files)}.mcap"
        self.stream = open(self.directory / path, "wb")
        self.writer = Writer(self.stream, chunk_size=CHUNK_SIZE, compression=CompressionType.ZSTD)
        self.writer.start(profile=Profile.ROS2, library="vicdata")
        self.schemas, self.channels = {}, {}
        self.files.append({"path": path, "first": None, "last": None, "count": 0})

    def add(self, schema, channel, message) -> None:
        if schema.id not in self.schemas:
            self.schemas[schema.id] = self.writer.register_schema(ros2_type(schema.name), schema.encoding, schema.data)
        if channel.id not in self.channels:
            meta = {"offered_qos_profiles": QOS_TEXT, **(channel.metadata or {})}
            self.channels[channel.id] = self.writer.register_channel(channel.topic, channel.message_encoding,
                                                                     self.schemas[schema.id], meta)
        self.writer.add_message(self.channels[channel.id], message.log_time, message.data, message.publish_time,
                                message.sequence)
        entry = self.files[-1]
        entry["first"] = message.log_time if entry["first"] is None else entry["first"]
        entry["last"], entry["count"] = message.log_time, entry["count"] + 1

    def close(self) -> None:
        if self.writer is not None:
            self.writer.finish()
        if self.stream is not None:
            self.stream.close()
        self.stream = self.writer = None


def check_out(out: Path, overwrite: bool, inputs=()) -> None:
    """``out`` may be written: new, empty, or a recording vicdata wrote (replaced only with
    ``overwrite``; :mod:`vicdata.outputs`)."""
    outputs.claim(out, "recording", overwrite, inputs=inputs)


def write_rosbag2(source: str | Path, out: str | Path, max_bag_duration_s: float | None = None,
                  overwrite: bool = False) -> dict:
    """Copy the messages of the MCAP file ``source`` into the rosbag2 directory ``out`` (written
    beside it and moved into place whole; a new file starts when the open one spans
    ``max_bag_duration_s``); returns ``{"dir", "files", "messages"}``."""
    source, out = Path(source), Path(out).resolve()
    if max_bag_duration_s is not None and not max_bag_duration_s > 0:
        raise VicdataError(f"--max-bag-duration {max_bag_duration_s}: must be > 0 seconds")
    check_out(out, overwrite)
    tmp = out.with_name(f".{out.name}.partial")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    split = _SplitWriter(tmp, out.name)
    limit = int(max_bag_duration_s * 1e9) if max_bag_duration_s else None
    topics: dict[str, dict] = {}
    try:
        with open(source, "rb") as f:
            for schema, channel, message in make_reader(f).iter_messages(log_time_order=True):
                current = split.files[-1] if split.files else None
                if current is None or (limit and current["first"] is not None
                                       and message.log_time - current["first"] >= limit):
                    split.start()
                split.add(schema, channel, message)
                topic = topics.setdefault(channel.topic, {"type": ros2_type(schema.name), "count": 0,
                                                          "format": channel.message_encoding})
                topic["count"] += 1
        split.close()
        if not topics:
            raise VicdataError(f"{source}: holds no message to write")
        _write_metadata(tmp, split.files, topics)
    except BaseException:
        split.close()
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    outputs.replace(tmp, out, "recording")
    return {"dir": out, "files": [out / e["path"] for e in split.files],
            "messages": sum(e["count"] for e in split.files)}


def _write_metadata(directory: Path, files: list[dict], topics: dict) -> None:
    start, end = min(e["first"] for e in files), max(e["last"] for e in files)
    info = {
        "version": 9, "storage_identifier": "mcap",
        "duration": {"nanoseconds": int(end - start)}, "starting_time": _ns(start),
        "message_count": sum(e["count"] for e in files),
        "topics_with_message_count": [
            {"topic_metadata": {"name": name, "type": t["type"], "serialization_format": t["format"],
                                "offered_qos_profiles": copy.deepcopy(QOS), "type_description_hash": ""},
             "message_count": t["count"]} for name, t in topics.items()],
        "compression_format": "", "compression_mode": "",
        "relative_file_paths": [e["path"] for e in files],
        "files": [{"path": e["path"], "starting_time": _ns(e["first"]),
                   "duration": {"nanoseconds": int(e["last"] - e["first"])}, "message_count": e["count"]}
                  for e in files],
        "custom_data": None, "ros_distro": "",
    }
    (directory / METADATA).write_text(yaml.safe_dump({"rosbag2_bagfile_information": info}, sort_keys=False))
