"""``vicdata inspect PATH...``: what a recording holds, before writing a mapping for it.

A recording is an MCAP file, a rosbag2 directory or the split files of one recording
(:mod:`vicdata.flight.recording`); its files are listed with their message counts.

Per topic: message type and encoding, message count, rate, gaps (intervals longer than the
mapping's ``dropout_factor`` nominal periods), and for the ROS types vicdata reads, the header
frame ids and the header-vs-log clock offset. Other topics (cameras, point clouds) are counted
from their records without decoding. A suggested mapping YAML assigns the roles it recognises
by message type (and, between several candidates, by topic name and rate), and the frame
conventions (``body_frame``, ``world_frame``) from the odometry's frame ids (``*_ned``,
``*_frd``, as PX4 bridges name them) and the IMU's gravity reading; ``--plot`` draws the raw
F/T, the attitude and the position over log time.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import yaml

from vicdata.control.rotations import quat_to_mat, mat_to_euler
from vicdata.flight import ros_messages as ros
from vicdata.flight.mapping import DATATYPES, DEFAULT, ROLES
from vicdata.control.impedance import GRAVITY
from vicdata.flight.mcap_io import LogRead
from vicdata.flight.recording import Recording, recordings, scan_recording
from vicdata.flight.ros_messages import ros2_type
from vicdata.flight.timeseries import clock_offset
from vicdata.plotting import plt

NAME_HINTS = {"reference": r"ref|setpoint|target|goal|cmd|desired", "surface": r"surface|wall|plane",
              "gains": r"gain|impedance|stiff"}


def _stamp(msg):
    h = getattr(msg, "header", None)
    return None if h is None else ros.to_ns(h.stamp)


def scan(rec: Recording | str | Path) -> tuple[LogRead, list]:
    """One pass over the recording: every channel's log times, messages decoded for the ROS
    types vicdata reads (what both the report and the plot use), and each file's figures."""
    rec = rec if isinstance(rec, Recording) else recordings([rec])[0]
    log, files, notes = scan_recording(rec, set(DATATYPES.values()))
    log.notes = notes
    return log, files


def inspect_log(path: Recording | str | Path, dropout_factor: float = DEFAULT["dropout_factor"],
                log: tuple[LogRead, list] | None = None) -> dict:
    """The report: ``{"file", "files", "messages", "duration_s", "damaged", "topics": {topic: {...}},
    "suggested"}`` (``log``: the result of :func:`scan`, if already read)."""
    log, files = log or scan(path)
    path = log.path
    origin = min((t.log_time[0] for t in log.topics.values() if t.log_time), default=0)
    topics = {}
    for name, tm in sorted(log.topics.items()):
        lt = (np.array(tm.log_time, dtype=np.int64) - origin) * 1e-9
        d = np.diff(np.sort(lt))
        period = float(np.median(d)) if len(d) else None
        gaps = d[d > dropout_factor * period] if period else np.array([])
        info = {"type": tm.datatype, "encoding": tm.encoding, "count": len(lt),
                "rate_hz": round(1.0 / period, 2) if period else None,
                "start_s": float(lt.min()) if len(lt) else None, "end_s": float(lt.max()) if len(lt) else None,
                "gaps": int(len(gaps)), "longest_gap_s": float(gaps.max()) if len(gaps) else 0.0}
        if tm.messages:
            stamps = [_stamp(m) for m in tm.messages]
            if all(s is not None for s in stamps) and any(stamps):
                st = (np.array(stamps, dtype=np.int64) - origin) * 1e-9
                info["clock_offset_s"] = round(clock_offset(st, lt[:len(st)]), 6)
                info["frame_ids"] = sorted({m.header.frame_id for m in tm.messages})
                if ros2_type(tm.datatype) == DATATYPES["odometry"]:
                    info["child_frame_ids"] = sorted({m.child_frame_id for m in tm.messages})
            else:
                info["clock_offset_s"] = None           # no header: dated by log time
            if ros2_type(tm.datatype) == DATATYPES["imu"]:
                info["accel_z_median"] = float(np.median([m.linear_acceleration.z for m in tm.messages]))
            if ros2_type(tm.datatype) == DATATYPES["gains"]:
                vals = np.array([list(m.data)[:2] for m in tm.messages if len(m.data) >= 2])
                info["value_range"] = [float(vals.min()), float(vals.max())] if len(vals) else None
        topics[name] = info
    report = {"file": str(path), "files": [{"path": str(f.path), "messages": f.messages} for f in files],
              "count_mismatches": log.notes, "messages": log.messages, "damaged": log.damaged,
              "duration_s": max((i["end_s"] for i in topics.values() if i["end_s"] is not None), default=0.0),
              "topics": topics}
    report["suggested"] = suggest_mapping(topics)
    return report


def suggest_mapping(topics: dict) -> dict:
    """{"topics": {role: topic}, ...} for the roles recognised by type; ``notes`` on choices."""
    chosen, notes = {}, []
    for role in ROLES:
        cands = [t for t, i in topics.items() if ros2_type(i["type"]) == DATATYPES[role] and t not in chosen.values()]
        if not cands:
            if role in ("odometry", "imu", "wrench"):
                notes.append(f"{role}: no {DATATYPES[role]} topic; the mapping needs one")
            continue
        if role in NAME_HINTS:
            named = [t for t in cands if re.search(NAME_HINTS[role], t, re.I)]
            rival = {"reference": "surface", "surface": "reference"}.get(role)
            others = [t for t in cands if t not in named
                      and not (rival and re.search(NAME_HINTS[rival], t, re.I))]
            if role == "reference" and not named:      # the fastest unnamed pose; the slowest is the wall
                others.sort(key=lambda t: -(topics[t]["rate_hz"] or 0))
            if role == "surface" and not named:
                others.sort(key=lambda t: topics[t]["rate_hz"] or 0)
            cands = named + others
            if not cands:
                continue
        chosen[role] = cands[0]
        if len(cands) > 1:
            notes.append(f"{role}: chose {cands[0]} of {cands}")
    out = {"topics": chosen, **suggest_frames(topics, chosen, notes), "ft_tare": "auto"}
    g = topics.get(chosen.get("gains", ""), {})
    if g.get("value_range") and g["value_range"][1] > 1.5:
        out["gains_units"] = "physical"
        notes.append(f"gains: values up to {g['value_range'][1]:.3g} > 1, read as physical (N/m, N m/rad)")
    if "surface" in chosen:
        out["surface_mount"] = {"rpy_deg": [0.0, 0.0, 0.0]}
        notes.append("surface_mount: set the rotation from the surface topic's frame to the wall frame "
                     "(x into the wall, z up the slide); ingest refuses a frame that does not look like a slide")
    out["notes"] = notes
    return out


FRAME_HINTS = {"world_frame": ("ned", r"(^|[_/])ned($|[_/])"), "body_frame": ("frd", r"(^|[_/])frd($|[_/])")}


def suggest_frames(topics: dict, chosen: dict, notes: list[str]) -> dict:
    """``body_frame`` / ``world_frame`` from the odometry's frame ids (``odom_ned``,
    ``base_link_frd``) and the IMU's median specific force on z (about -g: z down, FRD)."""
    odo = topics.get(chosen.get("odometry", ""), {})
    imu = topics.get(chosen.get("imu", ""), {})
    ids = {"world_frame": odo.get("frame_ids", []), "body_frame": odo.get("child_frame_ids", [])}
    out = {}
    for key, (value, pattern) in FRAME_HINTS.items():
        named = [f for f in ids[key] if re.search(pattern, f, re.I)]
        if named:
            out[key] = value
            notes.append(f"{key}: {value}, from the odometry's frame id {named[0]}")
    z = imu.get("accel_z_median")
    if z is not None and z < -GRAVITY / 2:
        if out.get("body_frame") != "frd":
            notes.append(f"body_frame: frd, from the IMU: it reads {z:+.2f} m/s^2 on z (median), gravity's "
                         "reaction on a z-down body")
        out["body_frame"] = "frd"
    elif z is not None and out.get("body_frame") == "frd":
        notes.append(f"body_frame: the frame id says frd but the IMU reads {z:+.2f} m/s^2 on z (z up?): check it")
    return {k: out[k] for k in ("body_frame", "world_frame") if k in out}


def suggested_yaml(report: dict) -> str:
    s = dict(report["suggested"])
    notes = s.pop("notes")
    head = f"# suggested by vicdata inspect {report['file']}\n" + "".join(f"# {n}\n" for n in notes)
    return head + yaml.safe_dump(s, sort_keys=False)


def format_report(report: dict) -> str:
    lines = [f"{report['file']}: {report['messages']} messages, {report['duration_s']:.2f} s"
             + (f"; {report['damaged']}" if report["damaged"] else "")]
    if len(report.get("files", [])) > 1 or report.get("count_mismatches"):
        lines += [f"  file {Path(f['path']).name}: {f['messages']} messages" for f in report["files"]]
        lines += [f"  count mismatch: {n}" for n in report.get("count_mismatches", [])]
    head = f"  {'topic':32s} {'type':30s} {'count':>7s} {'rate Hz':>8s} {'gaps':>5s} {'longest':>8s} {'offset s':>9s}  frames"
    lines.append(head)
    for name, i in report["topics"].items():
        off = i.get("clock_offset_s")
        lines.append(f"  {name:32s} {i['type']:30s} {i['count']:7d} {i['rate_hz'] or 0:8.2f} {i['gaps']:5d} "
                     f"{i['longest_gap_s']:8.3f} {'' if off is None else f'{off:+.4f}':>9s}  "
                     f"{','.join(i.get('frame_ids', [])) or ('(no header)' if 'clock_offset_s' in i else '-')}")
    return "\n".join(lines)


def plot_log(scanned: tuple[LogRead, list], report: dict, out: str | Path) -> Path:
    """Raw F/T, attitude (roll, pitch, yaw of the odometry pose) and position over log time, from
    the recording's :func:`scan`."""
    log = scanned[0]
    path = log.path
    s = report["suggested"]["topics"]
    wanted = {s[r] for r in ("wrench", "odometry") if r in s}
    origin = min(t.log_time[0] for t in log.topics.values() if t.log_time)
    fig, ax = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    for topic in wanted:
        tm = log.topics[topic]
        t = (np.array(tm.log_time[:len(tm.messages)], dtype=np.int64) - origin) * 1e-9
        if ros2_type(tm.datatype) == DATATYPES["wrench"]:
            f = np.array([[m.wrench.force.x, m.wrench.force.y, m.wrench.force.z] for m in tm.messages])
            for k, c in enumerate("xyz"):
                ax[0].plot(t, f[:, k], lw=0.6, label=f"F{c}")
            ax[0].set_ylabel(f"raw F/T force [N]\n{topic}")
        else:
            p = np.array([[m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z] for m in tm.messages])
            q = np.array([ros.q_wxyz(m.pose.pose.orientation) for m in tm.messages])
            rpy = np.rad2deg(mat_to_euler(quat_to_mat(q)))
            for k, c in enumerate(("roll", "pitch", "yaw")):
                ax[1].plot(t, rpy[:, k], lw=0.8, label=c)
            for k, c in enumerate("xyz"):
                ax[2].plot(t, p[:, k], lw=0.8, label=c)
            ax[1].set_ylabel(f"attitude [deg]\n{topic}")
            ax[2].set_ylabel("position [m]")
    for a in ax:
        a.grid(alpha=0.3)
        if a.lines:
            a.legend(loc="upper right", fontsize=8)
    ax[2].set_xlabel("log time [s]")
    ax[0].set_title(Path(path).name)
    fig.tight_layout()
    out = Path(out)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
