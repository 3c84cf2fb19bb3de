"""MCAP ingestion throughput: ``ingest`` messages/s vs merely iterating the decoded
messages with the mcap reader, same file, same run; and the cost of a camera in the
bag: the same log with an added 30 Hz 640x480 rgb8 ``sensor_msgs/Image`` topic (incompressible
pixels, 0.9 MB a frame), ingest time with it over without (``ingest_with_images_vs_without``,
target <= 2: only the mapped channels are decoded); and the same log as a rosbag2 directory of
five split files, ingest time per message against the single file
(``rosbag2_vs_single_per_message``, target <= 1: joining the files costs nothing per message).
Prints one JSON object as its last line."""
from __future__ import annotations

import json
import os
import shutil
import tempfile
import time
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")

from mcap.reader import make_reader  # noqa: E402
from mcap_ros2.decoder import DecoderFactory  # noqa: E402

from vicdata.flight.ingest import ingest  # noqa: E402
from vicdata.flight.rosbag2 import write_rosbag2  # noqa: E402
from vicdata.flight.synth import synth_flights  # noqa: E402


def iterate(path: Path) -> int:
    n = 0
    with open(path, "rb") as f:
        for _ in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
            n += 1
    return n


def with_images(src: Path, dst: Path, hz: float = 30.0, width: int = 640, height: int = 480) -> int:
    """Copy ``src`` to ``dst`` (raw records, same chunking) with a camera topic interleaved."""
    import numpy as np
    from mcap.reader import NonSeekingReader
    from mcap_ros2.writer import Writer as Ros2Writer

    from vicdata.flight import ros_messages as ros

    rng = np.random.default_rng(0)
    with open(src, "rb") as f:
        records = [(sch, ch, m) for sch, ch, m in NonSeekingReader(f).iter_messages(log_time_order=True)]
    t0, t1 = records[0][2].log_time, records[-1][2].log_time
    frames = np.arange(t0, t1, int(1e9 / hz))
    pixels = rng.integers(0, 256, width * height * 3, dtype=np.uint8).tobytes()
    with open(dst, "wb") as f:
        w = Ros2Writer(f, chunk_size=ros.CHUNK_SIZE)
        cam = w.register_msgdef("sensor_msgs/Image", ros.msgdef("sensor_msgs/Image"))
        raw = w._writer                                   # the underlying mcap writer: copy records as they are
        schemas, channels = {}, {}
        for sch, ch, _ in records:
            if ch.id not in channels:
                if sch.id not in schemas:
                    schemas[sch.id] = raw.register_schema(sch.name, sch.encoding, sch.data)
                channels[ch.id] = raw.register_channel(ch.topic, ch.message_encoding, schemas[sch.id])
        k = 0
        for sch, ch, m in records:
            while k < len(frames) and frames[k] <= m.log_time:
                msg = {"header": ros.header(int(frames[k]), "camera"), "height": height, "width": width,
                       "encoding": "rgb8", "is_bigendian": 0, "step": width * 3, "data": pixels}
                w.write_message("/camera/image_raw", cam, msg, log_time=int(frames[k]), publish_time=int(frames[k]))
                k += 1
            raw.add_message(channels[ch.id], m.log_time, m.data, m.publish_time, m.sequence)
        w.finish()
    return len(frames)


def main(rounds: int = 5) -> dict:
    tmp = Path(tempfile.mkdtemp(prefix="vicdata-ingest-"))
    log = synth_flights(tmp / "logs", count=1, seed=0, duration=10.0)[0]["file"]
    best_iter = best_ingest = 0.0
    for r in range(rounds):
        t0 = time.perf_counter()
        n = iterate(Path(log))
        best_iter = max(best_iter, n / (time.perf_counter() - t0))
        t0 = time.perf_counter()
        prov = ingest([log], tmp / f"ds{r}")
        best_ingest = max(best_ingest, prov["logs"][0]["messages"] / (time.perf_counter() - t0))
    big = tmp / "with-camera.mcap"
    images = with_images(Path(log), big)
    plain_s = camera_s = float("inf")
    for r in range(rounds):
        t0 = time.perf_counter()
        ingest([log], tmp / f"plain{r}")
        plain_s = min(plain_s, time.perf_counter() - t0)
        t0 = time.perf_counter()
        ingest([big], tmp / f"camera{r}")
        camera_s = min(camera_s, time.perf_counter() - t0)
    bag = write_rosbag2(log, tmp / "bag", max_bag_duration_s=2.0)
    bag_s = single_s = float("inf")
    for r in range(rounds):
        t0 = time.perf_counter()
        single = ingest([log], tmp / f"single{r}")
        single_s = min(single_s, time.perf_counter() - t0)
        t0 = time.perf_counter()
        split = ingest([bag["dir"]], tmp / f"bag{r}")
        bag_s = min(bag_s, time.perf_counter() - t0)
    per_single = single_s / single["logs"][0]["messages"]
    per_bag = bag_s / split["logs"][0]["messages"]
    sizes = (Path(log).stat().st_size, big.stat().st_size)
    shutil.rmtree(tmp, ignore_errors=True)
    return {"messages": n, "iterate_msgs_per_s": round(best_iter), "ingest_msgs_per_s": round(best_ingest),
            "ingest_vs_iterate": round(best_ingest / best_iter, 3), "rounds": rounds,
            "images": images, "log_mb": round(sizes[0] / 1e6, 1), "log_with_images_mb": round(sizes[1] / 1e6, 1),
            "ingest_s": round(plain_s, 3), "ingest_with_images_s": round(camera_s, 3),
            "ingest_with_images_vs_without": round(camera_s / plain_s, 3),
            "rosbag2_files": len(bag["files"]), "ingest_rosbag2_s": round(bag_s, 3), "ingest_single_s": round(single_s, 3),
            "rosbag2_vs_single_per_message": round(per_bag / per_single, 3)}


if __name__ == "__main__":
    r = main()
    print(f"ingest {r['ingest_msgs_per_s']} msgs/s vs iterate {r['iterate_msgs_per_s']} msgs/s "
          f"({r['ingest_vs_iterate']}x), {r['messages']} messages")
    print(f"with a 30 Hz 640x480 camera ({r['images']} images, {r['log_mb']} -> {r['log_with_images_mb']} MB): "
          f"{r['ingest_with_images_s']} s vs {r['ingest_s']} s = {r['ingest_with_images_vs_without']}x (target <= 2)")
    print(f"as a rosbag2 directory of {r['rosbag2_files']} files: {r['ingest_rosbag2_s']} s vs {r['ingest_single_s']} s "
          f"per message = {r['rosbag2_vs_single_per_message']}x (target <= 1)")
    print(json.dumps(r))
