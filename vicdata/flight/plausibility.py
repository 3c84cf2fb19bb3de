"""Checks that stop silent garbage: an ingested wall slide must look like one.

During the detected contact (every frame of every contact run), vicdata expects the tool to
press on the wall (normal force > 0), the vehicle to face the wall (attitude within 30 deg of
the wall frame), the tip to be at the wall plane (within 5 cm; only with a surface pose), and
the friction ratio to be a friction coefficient (in [-0.1, 1.5]). A check fails when most
(more than half) of the contact frames break it; the message names the mapping keys that
usually cause it. Over the whole log the stored gains must be normalised (within [-0.05, 1.05]
in 99 % of the frames): physical gains read as normalised are caught here. Two more checks
need no contact: the IMU must read gravity's reaction up the body z axis (median specific
force z > +g/2 over the log, as an FLU body hovering near level does; an FRD IMU read as FLU
reads -g), and the tool tip must sit outside the vehicle (further from the body origin than the
pole root, ``VehicleConfig.sensor_offset``).
"""
from __future__ import annotations

import numpy as np

from vicdata.config import VehicleConfig
from vicdata.control.impedance import GRAVITY
from vicdata.features.contact import RATIO_MIN_NORMAL, contact_frame_wrench

MOST = 0.5
MAX_ATTITUDE_DEG = 30.0
MAX_TIP_DISTANCE_M = 0.05
RATIO_RANGE = (-0.1, 1.5)
GAIN_SLACK = 0.05
GAINS_OUTSIDE = 0.01
"""The gains check fails when more than this share of frames is outside [-0.05, 1.05]."""
MIN_TIP_REACH_M = VehicleConfig.sensor_offset
"""A tip closer to the body origin than the pole root is inside the vehicle."""
FIXES = {
    "normal_force": "the projected normal force is negative in {share:.0%} of them (check ft_sign and "
                    "ft_mount.rpy_deg)",
    "attitude": "the attitude is more than 30 deg from the wall frame in {share:.0%} of them (median "
                "{value:.0f} deg; check surface_mount.rpy_deg: the rotation from the surface topic's frame to "
                "the wall frame, x into the wall, z up the slide)",
    "tip_distance": "the tip is more than 5 cm from the wall plane in {share:.0%} of them (median {value:.3f} m; "
                    "check surface_mount.rpy_deg, the surface topic, and tool.tip or tool.pole_length)",
    "gains": "the gains are outside [0, 1] in {share:.0%} of all frames (largest {value:.3g}; check "
             "gains_units: physical for N/m and N m/rad, and gain_ranges)",
    "imu_gravity": "the IMU reads {value:+.2f} m/s^2 on its z axis (median over the log) where a body whose z "
                   "is up reads about +9.8 (check body_frame: frd for an IMU with z down, as PX4 publishes it)",
    "tool_tip": "the tool tip is {value:.3f} m from the body origin, inside the vehicle (the pole root is "
                f"{MIN_TIP_REACH_M:g} m out; check tool.tip: the ball centre in the body frame, in metres)",
    "friction_ratio": "the friction ratio is outside [-0.1, 1.5] in {share:.0%} of them (median {value}; "
                      "check ft_mount.rpy_deg and surface_mount.rpy_deg)",
}


CONTACT_CHECKS = {"normal_force", "attitude", "tip_distance", "friction_ratio"}


def contact_frames(n: int, episodes) -> np.ndarray:
    on = np.zeros(n, dtype=bool)
    for _, onset, end in episodes:
        on[onset:end] = True
    return on


def tip_gap(sig: dict, tool: dict) -> np.ndarray:
    """Distance from the ball's surface to the wall plane x = 0 of the wall frame [m] (> 0: off
    the wall)."""
    return -sig["tip_position"][:, 0] - tool["tip_radius"]


def check(sig: dict, on: np.ndarray, tool: dict, has_surface: bool, tip: np.ndarray | None = None) -> dict:
    """``{"frames", "checks": {name: {"share", "value", "ok"}}, "failed": [name, ...]}`` over the
    contact frames ``on``; ``tip_distance`` is skipped without a surface pose. ``tip``: the tool
    tip in the body frame (checked against the vehicle)."""
    out = {"frames": int(on.sum()), "checks": {}, "failed": []}
    if tip is not None:
        reach = float(np.linalg.norm(tip))
        out["checks"]["tool_tip"] = {"share": 1.0 if reach < MIN_TIP_REACH_M else 0.0, "value": reach,
                                     "ok": reach >= MIN_TIP_REACH_M}
    if "imu_accel" in sig and np.isfinite(sig["imu_accel"][:, 2]).any():
        z = float(np.nanmedian(sig["imu_accel"][:, 2]))
        out["checks"]["imu_gravity"] = {"share": 1.0 if z < GRAVITY / 2 else 0.0, "value": z, "ok": z >= GRAVITY / 2}
    out["failed"] += [name for name, c in out["checks"].items() if not c["ok"]]
    if "gains" in sig:                     # every frame: gains stored normalised, as the sim stores them
        g = sig["gains"][np.all(np.isfinite(sig["gains"]), 1)]
        share = float(((g < -GAIN_SLACK) | (g > 1 + GAIN_SLACK)).any(1).mean()) if len(g) else 0.0
        out["checks"]["gains"] = {"share": share, "value": float(np.abs(g).max()) if len(g) else None,
                                  "ok": share <= GAINS_OUTSIDE}
        if share > GAINS_OUTSIDE:
            out["failed"].append("gains")
    if not on.any():
        return out
    cw = contact_frame_wrench(sig["wrench"][on], sig["quaternion"][on], tool["tool_mass"], tool["tool_arm"])
    normal, friction = cw["normal"], cw["friction"]
    q = sig["quaternion"][on]
    angle = np.rad2deg(2.0 * np.arccos(np.clip(np.abs(q[:, 0]) / np.linalg.norm(q, axis=1), 0.0, 1.0)))
    pressing = normal > RATIO_MIN_NORMAL
    ratio = np.where(pressing, friction / np.where(pressing, normal, 1.0), np.nan)
    outside = ~pressing | (ratio < RATIO_RANGE[0]) | (ratio > RATIO_RANGE[1])
    tests = {"normal_force": (normal < 0.0, normal),
             "attitude": (angle > MAX_ATTITUDE_DEG, angle),
             "friction_ratio": (outside, ratio[pressing] if pressing.any() else np.array([np.nan]))}
    if has_surface:
        gap = np.abs(tip_gap(sig, tool)[on])
        tests["tip_distance"] = (gap > MAX_TIP_DISTANCE_M, gap)
    for name, (bad, value) in tests.items():
        share = float(bad.mean())
        ok = share <= MOST
        finite = value[np.isfinite(value)]
        out["checks"][name] = {"share": share, "value": float(np.median(finite)) if len(finite) else None, "ok": ok}
        if not ok:
            out["failed"].append(name)
    return out


def message(log: str, result: dict) -> str:
    """One line: what failed during contact and which mapping keys to check."""
    what = "; ".join(FIXES[name].format(**result["checks"][name]) for name in result["failed"])
    if not set(result["failed"]) & CONTACT_CHECKS:
        return f"{log}: {what}; fix the mapping or pass --force to write it anyway"
    return (f"{log}: does not look like a wall slide: during the detected contact ({result['frames']} frames) "
            f"{what}; fix the mapping or pass --force to write it anyway")
