"""``vicdata export-mcap``: dataset episodes -> standard ROS 2 messages in an MCAP file.

Odometry (pose in ``world``, twist in the body per ROS convention), the raw F/T wrench, IMU,
the reference pose, the applied gains and the wall frame as a pose — the default topic layout
of :mod:`vicdata.flight.mapping`, so an exported file ingests back with the default mapping.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
from mcap_ros2.writer import Writer

from vicdata.control.rotations import quat_to_mat
from vicdata.data.load import load_dataset
from vicdata.errors import VicdataError
from vicdata.flight import ros_messages as ros
from vicdata.flight.mapping import DATATYPES, DEFAULT

BASE_TIME = 1_700_000_000.0
"""Epoch of the first exported frame [s] (fixed, so exports are reproducible)."""
EPISODE_GAP = 5.0
"""Idle seconds between exported episodes."""


def export_mcap(dataset, episodes: list[int] | None, out: str | Path) -> dict:
    """Write the chosen episodes (default: all) of ``dataset`` to ``out``; returns a summary."""
    ds = load_dataset(dataset, split="all")
    slices = ds.episode_slices()
    episodes = list(slices) if episodes is None else episodes
    bad = [e for e in episodes if e not in slices]
    if bad:
        raise VicdataError(f"--episodes: {bad} not in {dataset} (episodes 0..{max(slices)})")
    out = Path(out)
    tmp = out.with_name(out.name + ".tmp")
    fps = ds.fps
    topics = DEFAULT["topics"]
    n = 0
    with open(tmp, "wb") as f:
        w = Writer(f, chunk_size=ros.CHUNK_SIZE)
        schemas = {role: w.register_msgdef(DATATYPES[role], ros.msgdef(DATATYPES[role])) for role in topics}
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
                                             col["observation.angular_velocity"][k]),
                    "imu": ros.imu(t, col["observation.imu_gyro"][k], col["observation.imu_accel"][k], q),
                    "wrench": ros.wrench(t, col["observation.wrench"][k]),
                    "reference": ros.pose_stamped(t, col["observation.reference_position"][k], [1, 0, 0, 0]),
                    "gains": ros.float_array(col["observation.gains"][k], ["k_l", "k_a"]),
                }
                if k % fps == 0:
                    msgs["surface"] = ros.pose_stamped(t, [0, 0, 0], [1, 0, 0, 0])
                for role, msg in msgs.items():
                    w.write_message(topics[role], schemas[role], msg, log_time=ns, publish_time=ns)
                    n += 1
            start_ns += length * period_ns + int(EPISODE_GAP * 1e9)
        w.finish()
    tmp.replace(out)
    return {"file": out, "episodes": episodes, "messages": n}
