"""``vicdata ingest``: real-flight MCAP logs -> a LeRobot v3.0 dataset in the sim schema.

Per log: read the mapped topics (header stamps, or log time where a message has none — the
provenance says which), put every topic on the recorder clock (estimated clock offset per
topic), resample to the dataset fps (linear; slerp for orientations), express everything in
the wall frame from the surface pose, flag dropouts and non-finite samples per frame, segment
episodes at contact onset detected from the F/T normal force, and compute the same feature
pipeline as sim data. What a flight cannot know (true friction, teacher action, reward) is
absent from the dataset and listed as missing — never zero-filled.
"""
from __future__ import annotations

import hashlib
from concurrent.futures import ThreadPoolExecutor
import json
from pathlib import Path

import numpy as np

from vicdata import outputs
from vicdata.version import __version__
from vicdata.control.rotations import (euler_to_quat, mat_to_euler, quat_conj, quat_mul, quat_to_mat,
                                       quat_to_rotvec, rpy_deg_to_mat)
from vicdata.data.lerobot_v3 import DatasetFiles
from vicdata.data.publish import staged_dataset, writer_lock
from vicdata.data.provenance import SOURCE, dataset_key, register, source_columns
from vicdata.data.schema import ENV_STATE, env_state_pipeline, sim_features
from vicdata.data.splits import make_splits
from vicdata.errors import VicdataError
from vicdata.features.contact import contact_frame_wrench
from vicdata.features.pipeline import FeaturePipeline
from vicdata.flight import plausibility, ros_messages as ros
from vicdata.flight.frames import body_to_flu, to_enu_flu
from vicdata.flight.mapping import DATATYPES, REQUIRED_ROLES, ROLES, load_mapping, tip_body
from vicdata.flight.mcap_io import LogError
from vicdata.flight.recording import Recording, read_recording, recordings, scan_recording
from vicdata.flight.ros_messages import ros2_type
from vicdata.flight.tare import FREE_GAP_M, estimate_tare
from vicdata.flight.timeseries import (Series, clock_jump, clock_offset, clock_step, nonfinite_frames, resample_linear,
                                       resample_quat)

MISSING = ["privileged.friction", "privileged.normal", "privileged.heights", "privileged.gap",
           "privileged.in_contact", "action", "teacher.action", "next.reward"]
"""Sim-schema fields a flight cannot know; absent from ingested datasets."""
MIN_CONTACT_S = 0.2
MERGE_GAP_S = 0.3


def _extract(role: str, msgs) -> tuple[np.ndarray, np.ndarray | None]:
    """(values (N, D), header stamps (N,) or None) of one topic's decoded messages."""
    if role == "odometry":
        vals = [[m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z,
                 *ros.q_wxyz(m.pose.pose.orientation),
                 m.twist.twist.linear.x, m.twist.twist.linear.y, m.twist.twist.linear.z,
                 m.twist.twist.angular.x, m.twist.twist.angular.y, m.twist.twist.angular.z] for m in msgs]
    elif role == "imu":
        vals = [[m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z,
                 m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z] for m in msgs]
    elif role == "wrench":
        vals = [[m.wrench.force.x, m.wrench.force.y, m.wrench.force.z,
                 m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z] for m in msgs]
    elif role in ("reference", "surface"):
        vals = [[m.pose.position.x, m.pose.position.y, m.pose.position.z, *ros.q_wxyz(m.pose.orientation)]
                for m in msgs]
    elif role == "gains":
        vals = [list(m.data)[:2] for m in msgs]
    else:  # pragma: no cover
        raise ValueError(role)
    stamps = None if role == "gains" else np.array([ros.to_ns(m.header.stamp) for m in msgs], dtype=np.int64)
    return np.array(vals, dtype=np.float64), stamps


def read_series(rec: Recording, mapping: dict, salvage: bool, report: dict) -> dict[str, Series]:
    """Each mapped topic of the recording as a Series on the recorder clock, in seconds since
    its first message (``report["time_origin"]``, absolute; float64 keeps sub-nanosecond
    resolution), in the ENU world and FLU body frames (:mod:`vicdata.flight.frames`)."""
    topics = mapping["topics"]
    wanted = {topics[r] for r in ROLES if not (r == "gains" and mapping["gains_constant"] is not None)}
    log, files, notes, back = read_recording(rec, wanted, salvage)
    if notes:
        report["counts_salvaged"] = notes
    if back:
        report["clock_back"] = back
    if len(rec.files) > 1 or rec.metadata is not None:
        report["files"] = [{"path": str(f.path), "messages": f.messages} for f in files]
    if log.damaged:
        if not salvage:
            raise LogError(f"{rec.path}: {log.damaged}; pass --salvage to ingest the messages before the damage")
        report["salvaged"] = {"where": log.damaged, "messages": log.messages, "bytes_read": log.bytes_read}
    report["messages"] = log.messages
    every = set().union(*(f.topics for f in files))
    report["other_topics"] = sorted(every - set(topics.values()))
    found = {t: m.datatype for t, m in log.topics.items()}
    lacking = [r for r in REQUIRED_ROLES if topics[r] not in found]
    if lacking:
        everything = {t: m.datatype for t, m in scan_recording(rec, set())[0].topics.items()} \
            if not log.damaged else found
        raise LogError(f"{rec.path}: topics for {lacking} not found; the mapping expects "
                       f"{ {r: topics[r] for r in ROLES} }, the log has {everything}")
    if mapping["gains_constant"] is not None and topics["gains"] in every:
        raise LogError(f"{rec.path}: holds gains on {topics['gains']} and the mapping gives gains_constant; "
                       "remove gains_constant to read the logged gains")
    for role in ROLES:
        tm = log.topics.get(topics[role])
        if tm is not None and ros2_type(tm.datatype) != DATATYPES[role]:
            raise LogError(f"{rec.path}: topics.{role}: {topics[role]} is {tm.datatype}; the {role} role "
                           f"reads {DATATYPES[role]}")
    out = {}
    origin = min(tm.log_time[0] for tm in log.topics.values() if tm.log_time)      # [ns]
    report["time_origin"] = origin * 1e-9
    for role in ROLES:
        tm = log.topics.get(topics[role])
        if tm is None:
            report.setdefault("absent_roles", []).append(role)
            continue
        vals, stamps = _extract(role, tm.messages)
        vals = to_enu_flu(role, vals, mapping, mapping["twist_frame"])
        log_t = (np.array(tm.log_time, dtype=np.int64) - origin) * 1e-9
        no_header = stamps is None or np.all(stamps == 0)    # unset stamps: fall back to log time
        source = "header"
        if mapping["time"] == "log" or no_header:
            t, source, offset = log_t, "log", 0.0
        else:
            stamps = (stamps - origin) * 1e-9
            jump = clock_jump(stamps)          # in the order recorded (log time)
            if jump is not None:
                i, before, after = jump
                if not salvage:
                    raise LogError(f"{rec.path}: {clock_step(f'topics.{role}: {topics[role]}: its header clock', jump)}"
                                   ", or time: log to date them by the recorder")
                report.setdefault("clock_back", {})[topics[role]] = {"clock": "header", "at_s": before,
                                                                    "back_s": before - after}
                stamps, log_t, vals = stamps[:i], log_t[:i], vals[:i]
            offset = clock_offset(stamps, log_t)
            t = stamps + offset
        order = np.argsort(t, kind="stable")
        t, vals = t[order], vals[order]
        finite = np.all(np.isfinite(vals), axis=1)
        bad_t = t[~finite]
        if (~finite).any():
            report.setdefault("nonfinite", {})[role] = int((~finite).sum())
        out[role] = Series(t[finite], vals[finite], source, offset, bad_t)
        report.setdefault("time", {})[role] = {"source": source, "clock_offset_s": offset,
                                               "rate_hz": round(1.0 / out[role].period, 2)}
    return out


def ft_mount(mapping: dict) -> tuple[np.ndarray, np.ndarray]:
    """The F/T sensor's rotation (sensor axes -> FLU body axes) and its origin from the pole
    root (FLU body axes, m): ``ft_mount`` turned from ``body_frame``."""
    B = body_to_flu(mapping)
    mount = mapping["ft_mount"]
    return B @ rpy_deg_to_mat(mount["rpy_deg"]), B @ np.asarray(mount["translation"], dtype=float)


def resample(series: dict[str, Series], mapping: dict) -> tuple[np.ndarray, dict, dict]:
    fps, factor = mapping["fps"], mapping["dropout_factor"]
    t0 = max(series[r].t[0] for r in REQUIRED_ROLES)
    t1 = min(series[r].t[-1] for r in REQUIRED_ROLES)
    if t1 <= t0:
        raise LogError("the required topics do not overlap in time")
    grid = t0 + np.arange(int(np.floor((t1 - t0) * fps + 1e-6)) + 1) / fps
    sig, flags = {}, {"dropout": {}, "nonfinite": {}}
    odo = series["odometry"]
    pos, d_odo = resample_linear(Series(odo.t, odo.values[:, :3]), grid, factor)
    quat, _ = resample_quat(Series(odo.t, odo.values[:, 3:7]), grid, factor)
    vel, _ = resample_linear(Series(odo.t, odo.values[:, 7:10]), grid, factor)
    omega, _ = resample_linear(Series(odo.t, odo.values[:, 10:13]), grid, factor)
    imu, d_imu = resample_linear(series["imu"], grid, factor)
    wr, d_wr = resample_linear(series["wrench"], grid, factor)
    flags["dropout"].update(odometry=d_odo, imu=d_imu, wrench=d_wr)
    # the wall frame (x: normal into the wall, z: up the sliding path) from the surface pose
    if "surface" in series:
        s = series["surface"].values
        origin, q_ws = s[:, :3].mean(0), s[-1, 3:7] / np.linalg.norm(s[-1, 3:7])
    else:
        origin, q_ws = np.zeros(3), np.array([1.0, 0.0, 0.0, 0.0])
    q_mount = euler_to_quat(np.deg2rad(np.array(mapping["surface_mount"]["rpy_deg"]))[None])[0]
    q_ws = quat_mul(q_ws, q_mount)[0]            # R_world_wall = R_world_surface R_mount
    R_ws = quat_to_mat(q_ws[None])[0]
    to_wall = lambda p: (p - origin) @ R_ws            # noqa: E731 - R^T (p - o), row-wise
    R = quat_to_mat(quat)
    v_world = np.einsum("bij,bj->bi", R, vel) if mapping["twist_frame"] == "body" else vel
    if mapping["twist_frame"] == "world":           # body rates, as simulated datasets store them
        omega = np.einsum("bji,bj->bi", R, omega)
    q_wall = quat_mul(quat_conj(q_ws), quat)
    sig["position"], sig["quaternion"] = to_wall(pos), q_wall
    sig["linear_velocity"] = v_world @ R_ws
    sig["angular_velocity"], sig["imu_gyro"], sig["imu_accel"] = omega, imu[:, :3], imu[:, 3:]
    R_m, r_m = ft_mount(mapping)
    f = wr[:, :3] @ R_m.T
    tau = wr[:, 3:] @ R_m.T + np.cross(r_m, f)
    sig["wrench"] = mapping["ft_sign"] * np.concatenate([f, tau], 1)
    R_wall = quat_to_mat(q_wall)
    sig["tip_position"] = sig["position"] + R_wall @ tip_body(mapping)
    sig["attitude_rpy"] = mat_to_euler(R_wall)
    if "reference" in series:
        ref, d_ref = resample_linear(Series(series["reference"].t, series["reference"].values[:, :3]), grid, factor)
        q_ref, _ = resample_quat(Series(series["reference"].t, series["reference"].values[:, 3:7]), grid, factor)
        sig["reference_position"] = to_wall(ref)
        sig["reference_velocity"] = np.gradient(sig["reference_position"], 1.0 / fps, axis=0)
        sig["position_error"] = sig["position"] - sig["reference_position"]
        q_ref_wall = quat_mul(quat_conj(q_ws), q_ref)
        sig["attitude_error"] = quat_to_rotvec(quat_mul(quat_conj(q_ref_wall), q_wall))
        flags["dropout"]["reference"] = d_ref
    if "gains" in series or mapping["gains_constant"] is not None:
        if mapping["gains_constant"] is not None:         # a rig that logs none: its controller's constants
            sig["gains"] = np.tile(np.asarray(mapping["gains_constant"], dtype=float), (len(grid), 1))
            flags["dropout"]["gains"] = np.zeros(len(grid), dtype=bool)
        else:
            sig["gains"], flags["dropout"]["gains"] = resample_linear(series["gains"], grid, factor)
        if mapping["gains_units"] == "physical":          # N/m, N m/rad -> [0, 1] as sim datasets store them
            lo = np.array([mapping["gain_ranges"]["k_l"][0], mapping["gain_ranges"]["k_a"][0]])
            hi = np.array([mapping["gain_ranges"]["k_l"][1], mapping["gain_ranges"]["k_a"][1]])
            sig["gains"] = (sig["gains"] - lo) / (hi - lo)
    for role, s in series.items():
        if role != "surface":
            flags["nonfinite"][role] = nonfinite_frames(s, grid, fps)
    return grid, sig, flags


def contact_runs(on: np.ndarray, fps: float) -> list[list[int]]:
    """[start, end) frame runs where ``on`` holds, breaks shorter than MERGE_GAP_S merged and
    runs shorter than MIN_CONTACT_S dropped."""
    edges = np.flatnonzero(np.diff(np.r_[0, on.astype(np.int8), 0]))
    merged: list[list[int]] = []
    for a, b in zip(edges[::2], edges[1::2]):
        if merged and a - merged[-1][1] <= MERGE_GAP_S * fps:
            merged[-1][1] = int(b)
        else:
            merged.append([int(a), int(b)])
    return [r for r in merged if r[1] - r[0] >= MIN_CONTACT_S * fps]


def bridge_dropouts(on: np.ndarray, dropout: np.ndarray) -> np.ndarray:
    """Contact through an F/T dropout: frames of a dropout count as contact when the frames on
    both sides of it are in contact (the contact did not end: the slide stays one episode and
    its frames keep their ``flight.dropout`` flag), as no contact otherwise."""
    out = on & ~dropout
    edges = np.flatnonzero(np.diff(np.r_[0, dropout.astype(np.int8), 0]))
    for a, b in zip(edges[::2], edges[1::2]):
        if a > 0 and b < len(on) and on[a - 1] and on[b]:
            out[a:b] = True
    return out


def segment(grid: np.ndarray, sig: dict, flags: dict, mapping: dict,
            threshold: float | None = None) -> list[tuple[int, int, int]]:
    """(start, onset, end) frame indices of each contact episode: approach before onset, the
    contact run (short breaks merged), detach at its end. Contact = the magnitude of the wall's
    force on the tool (tared, tool weight removed) above ``threshold`` (default the mapping's
    ``contact_threshold``) where the F/T topic has no dropout. The magnitude does not depend on
    the frames, so a wrong mount still finds the contact the plausibility checks then judge."""
    fps = mapping["fps"]
    tool = mapping["tool"]
    force = contact_frame_wrench(sig["wrench"], sig["quaternion"], tool["tool_mass"], tool["tool_arm"])["force"]
    limit = mapping["contact_threshold"] if threshold is None else threshold
    on = bridge_dropouts(np.linalg.norm(force, axis=1) > limit, flags["dropout"]["wrench"])
    merged = contact_runs(on, fps)
    gap = np.zeros(len(grid), dtype=bool)
    for role in REQUIRED_ROLES:
        gap |= flags["dropout"][role]
    episodes, last_end = [], 0
    for a, b in merged:
        start = max(last_end, a - int(round(mapping["approach_s"] * fps)))
        while start < a and gap[start]:          # do not open an episode inside a recording gap
            start += 1
        episodes.append((start, a, b))
        last_end = b
    return episodes


HASH_BLOCK = 32 << 20
"""Bytes per read while hashing: the hashing thread gives the GIL back during each read and
each update, and waits up to the interpreter's switch interval (5 ms) to take it again, so
large blocks keep it off the reader's path (1 MB blocks cost ~1.4 s of waiting on 278 MB)."""


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(HASH_BLOCK), b""):
            h.update(block)
    return h.hexdigest()


def tare_wrench(grid: np.ndarray, sig: dict, flags: dict, mapping: dict, log: str, has_surface: bool) -> dict:
    """Remove the F/T bias from ``sig["wrench"]`` in place (``ft_tare``); the tare record (bias in
    body axes as stored, and in the sensor's own axes as it reads) with the contact threshold."""
    spec = mapping["ft_tare"]
    if spec == "none":
        return {"method": "none", "threshold_n": mapping["contact_threshold"]}
    valid = ~(flags["dropout"]["wrench"] | flags["dropout"]["odometry"])
    free = None
    if has_surface:                      # the tip's distance from the wall plane says what is free flight
        free = plausibility.tip_gap(sig, mapping["tool"]) > FREE_GAP_M
    tare = estimate_tare(grid, sig["wrench"], sig["quaternion"], mapping["tool"], spec,
                         mapping["contact_threshold"], mapping["fps"], log, valid, free)
    bias = np.array(tare["bias"])
    sig["wrench"] = sig["wrench"] - bias
    R_m, r_m = ft_mount(mapping)
    f_b, tau_b = mapping["ft_sign"] * bias[:3], mapping["ft_sign"] * bias[3:]
    tare["bias_sensor"] = [float(v) for v in np.r_[R_m.T @ f_b, R_m.T @ (tau_b - np.cross(r_m, f_b))]]
    return tare


def read_and_check(rec: Recording, mapping: dict, salvage: bool, force: bool, hasher: ThreadPoolExecutor):
    """One recording read, aligned, tared, segmented and checked: (report, grid, signals, flags, episodes)."""
    digests = [hasher.submit(_sha256, f) for f in rec.files]
    report = {"file": str(rec.path), "name": rec.name}
    path = rec.path
    series = read_series(rec, mapping, salvage, report)
    grid, sig, flags = resample(series, mapping)
    report["ft_tare"] = tare_wrench(grid, sig, flags, mapping, str(path), "surface" in series)
    eps = segment(grid, sig, flags, mapping, report["ft_tare"]["threshold_n"])
    result = plausibility.check(sig, plausibility.contact_frames(len(grid), eps), mapping["tool"], "surface" in series,
                                tip_body(mapping))
    report["plausibility"] = result
    warnings = [f"salvaged the messages before a clock step: {name} goes back {step['back_s']:.3f} s at "
                f"{step['at_s']:.3f} s ({step['clock']} time); the rest of the topic is not ingested"
                for name, step in report.get("clock_back", {}).items()]
    if result["failed"]:
        if not force:
            raise LogError(plausibility.message(str(path), result))
        result["forced"] = True
        warnings.append("written with --force: " + plausibility.message(str(path), result))
    if not eps:
        warnings.append("no contact found; the whole log is one episode")
        eps = [(0, 0, len(grid))]
    if warnings:
        report["warning"] = "; ".join(warnings)
    hashes = [d.result() for d in digests]
    if "files" in report:
        for entry, h in zip(report["files"], hashes):
            entry["sha256"] = h
        report["sha256"] = hashlib.sha256("".join(hashes).encode()).hexdigest()
    else:
        report["sha256"] = hashes[0]
    return report, grid, sig, flags, eps


def ingest(logs: list[str | Path], out: str | Path, mapping_path: str | Path | None = None,
           pipeline: str = "paper6", salvage: bool = False, overwrite: bool = False,
           force: bool = False) -> dict:
    """Ingest ``logs`` into a dataset at ``out``; returns the provenance written.

    :param force: write a log that fails the plausibility checks (the failure is recorded in the
        provenance as ``logs[i].plausibility`` and ``warning``) instead of refusing it."""
    with writer_lock(out, "ingest"):
        return _ingest(logs, out, mapping_path, pipeline, salvage, overwrite, force)


def _ingest(logs: list[str | Path], out: str | Path, mapping_path: str | Path | None = None,
           pipeline: str = "paper6", salvage: bool = False, overwrite: bool = False,
           force: bool = False) -> dict:
    out = Path(out)
    mapping = load_mapping(mapping_path)
    pipe = FeaturePipeline.from_arg(pipeline, fps=mapping["fps"])
    pipe.spec["contact"] = {"tool_mass": mapping["tool"]["tool_mass"], "tool_arm": mapping["tool"]["tool_arm"]}
    pipe = FeaturePipeline(pipe.spec, mapping["fps"])
    outputs.claim(out, "dataset", overwrite, inputs=[*logs, mapping_path, pipeline])
    if not logs:
        raise VicdataError("no logs given")
    reports, per_log = [], []
    with ThreadPoolExecutor(1) as hasher:     # hashing a big bag overlaps with reading it (hashlib frees the GIL)
        for rec in recordings(logs):           # read and check everything before writing anything
            report, grid, sig, flags, eps = read_and_check(rec, mapping, salvage, force, hasher)
            reports.append(report)
            per_log.append((rec, grid, sig, flags, eps))
    present = [k for k in per_log[0][2] if all(k in p[2] for p in per_log)]
    env_pipe = env_state_pipeline(pipe.spec["contact"], mapping["fps"])
    with_env = all(src in present for src in env_pipe.sources)     # the F/T, attitude and IMU roles
    features = {k: v for k, v in sim_features(pipe.names).items()
                if (k.startswith("observation.") and k[len("observation."):] in present)
                or k in ("observation.state", "next.done", SOURCE) or (k == ENV_STATE and with_env)}
    key = dataset_key({"logs": [r.get("sha256") or r.get("file") for r in reports], "mapping": mapping,
                       "pipeline": pipe.to_dict()})
    roles = [r for r in ROLES if r != "surface"]
    features["flight.dropout"] = {"dtype": "bool", "shape": [len(roles)], "names": roles}
    features["flight.nonfinite"] = {"dtype": "bool", "shape": [len(roles)], "names": roles}
    missing = [k for k in sim_features(pipe.names) if k not in features]
    with staged_dataset(out) as final:
        files = DatasetFiles(final, features, fps=mapping["fps"], robot_type="omnidirectional-aerial-vehicle")
        episodes = []
        for (rec, grid, sig, flags, eps), report in zip(per_log, reports):
            for start, onset, end in eps:
                sl = slice(start, end)
                signals = {k: v[sl] for k, v in sig.items()}
                cols = {f"observation.{k}": v for k, v in signals.items() if f"observation.{k}" in features}
                cols["observation.state"] = pipe.transform(signals)
                if with_env:
                    cols[ENV_STATE] = env_pipe.transform(signals)
                done = np.zeros(end - start, dtype=bool)
                done[-1] = True
                cols["next.done"] = done
                cols[SOURCE] = source_columns(key, len(episodes), end - start)
                for name in ("dropout", "nonfinite"):
                    cols[f"flight.{name}"] = np.stack(
                        [flags[name].get(r, np.ones(len(grid), dtype=bool) if name == "dropout"
                                         else np.zeros(len(grid), dtype=bool))[sl] for r in roles], 1)
                files.add_episode(cols, task=f"slide the tool up the wall (flight {rec.name})")
                t0 = report["time_origin"]
                episodes.append({"index": len(episodes), "log": rec.name, "start_time": t0 + float(grid[start]),
                                 "contact_onset_time": t0 + float(grid[onset]),
                                 "contact_onset_s": float((onset - start) / mapping["fps"]),
                                 "length": end - start,
                                 "dropout_frames": {r: int(flags["dropout"][r][sl].sum()) for r in flags["dropout"]},
                                 "nonfinite_frames": {r: int(v[sl].sum()) for r, v in flags["nonfinite"].items()}})
        files.finish()
        provenance = {"vicdata_version": __version__, "format": "vicdata dataset 1", "source": "flight",
                      "logs": reports, "mapping": mapping, "pipeline": pipe.to_dict(), "missing": missing,
                      "episodes": episodes, "splits": make_splits(len(episodes), 0), "complete": True, "key": str(key)}
        (final / "meta" / "vicdata.json").write_text(json.dumps(provenance, indent=1, sort_keys=True))
        register(key, provenance)
    return provenance
