"""The F/T sensor's bias, estimated in free flight and removed before projection (``ft_tare``).

A strain-gauge F/T sensor reads a bias of up to several newtons that drifts with temperature;
vicdata's contact detector and friction ratio assume it is gone. In free flight the sensor
should read only the load that holds the tool (:func:`free_flight_load`); the mean of what it
reads beyond that, over a quiet window, is the bias.

``auto`` takes the log's first ``QUIET_START_S`` as free flight (a log starts before the
approach), follows the smoothed residual until it departs from that start by more than
``DEPART_K`` standard deviations on some axis (and by ``DEPART_MIN_N`` newtons), and averages
the residual up to ``GUARD_S`` before the departure. ``{window_s: [t0, t1]}`` uses the given
window (seconds from the log's first message). Either way the contact threshold becomes the
larger of the mapping's ``contact_threshold`` and ``NOISE_K`` times the tared force noise
(per-axis RMS) in the window.
"""
from __future__ import annotations

import numpy as np

from vicdata.features.contact import free_flight_load
from vicdata.flight.mcap_io import LogError

QUIET_START_S = 0.5
"""auto: the start of the log taken as free flight [s]."""
SMOOTH_S = 0.05
"""Moving average of the residual while looking for the departure [s] (rotor vibration)."""
DEPART_K = 6.0
DEPART_MIN_N = 0.3
GUARD_S = 0.3
"""The window ends this long before the departure [s]."""
MIN_WINDOW_S = 0.5
FREE_GAP_M = 0.005
"""With a surface pose, auto keeps frames whose tip is at least this far from the wall plane."""
NOISE_K = 4.0
"""Contact threshold >= NOISE_K x the tared force noise: a 3-axis Gaussian's norm exceeds 4 sigma
in ~1e-3 of the frames, far from a 0.2 s contact run."""


def _moving_average(x: np.ndarray, n: int) -> np.ndarray:
    if n <= 1:
        return x
    c = np.cumsum(np.vstack([np.zeros((1, x.shape[1])), x]), 0)
    out = (c[n:] - c[:-n]) / n
    return np.vstack([np.repeat(out[:1], n - 1, 0), out])


def estimate_tare(t: np.ndarray, wrench: np.ndarray, quat: np.ndarray, tool: dict, spec,
                  contact_threshold: float, fps: float, log: str, valid: np.ndarray | None = None,
                  free: np.ndarray | None = None) -> dict:
    """The bias (6,) of ``wrench`` (B, 6: body axes, mounted and signed) and the threshold.

    :param t: frame times [s] from the log's first message.
    :param quat: body attitudes in a z-up frame (B, 4).
    :param valid: frames whose F/T and attitude are recorded (no dropout); the others are left out.
    :param free: auto only: frames known to be in free flight from geometry (the tip away from
        the wall plane; given when the surface pose is known); the window keeps only those, unless
        they are not most of it (then the geometry is suspect and a ``note`` says so).
    :returns: ``{"method", "window_s", "bias", "noise_n", "threshold_n"}``.
    """
    residual = wrench - free_flight_load(quat, tool["tool_mass"], tool["tool_arm"])
    if spec == "auto":
        n0 = int(round(QUIET_START_S * fps))
        if len(t) < 2 * n0:
            raise LogError(f"{log}: ft_tare auto: the log is shorter than {2 * QUIET_START_S} s; "
                           "give ft_tare: {window_s: [t0, t1]} or none")
        smooth = _moving_average(residual[:, :3], max(1, int(round(SMOOTH_S * fps))))
        base, spread = np.median(smooth[:n0], 0), np.maximum(smooth[:n0].std(0), 1e-6)
        z = np.abs(smooth - base) / spread
        away = (z.max(1) > DEPART_K) & (np.linalg.norm(smooth - base, axis=1) > DEPART_MIN_N)
        away[:n0] = False
        depart = int(np.argmax(away)) if away.any() else len(t)
        end = depart - int(round(GUARD_S * fps)) if away.any() else len(t)
        if end < int(round(MIN_WINDOW_S * fps)):
            raise LogError(f"{log}: ft_tare auto: the F/T reading departs from free flight at "
                           f"{t[min(depart, len(t) - 1)]:.2f} s, leaving no quiet window of {MIN_WINDOW_S} s "
                           "before it; give ft_tare: {window_s: [t0, t1]} (free flight) or none")
        window = slice(0, end)
    else:
        t0, t1 = spec["window_s"]
        inside = np.flatnonzero((t >= t0) & (t <= t1))
        if len(inside) < 2:
            raise LogError(f"{log}: ft_tare.window_s {[t0, t1]}: no frames there (the log's frames span "
                           f"{t[0]:.2f}-{t[-1]:.2f} s from its first message)")
        window = slice(int(inside[0]), int(inside[-1]) + 1)
    use = np.arange(len(t))[window]
    if valid is not None:
        use = use[valid[use]]
    note = None
    if spec == "auto" and free is not None:
        if free[use].mean() < 0.5 or free[use].sum() < MIN_WINDOW_S * fps:
            # geometry and F/T disagree: a wrong frame or mount, which the plausibility checks name
            note = (f"the tip is within {FREE_GAP_M * 1000:.0f} mm of the wall plane in "
                    f"{1 - free[use].mean():.0%} of the quiet window; the window is from the F/T alone")
        else:
            use = use[free[use]]
    if len(use) < 2:
        raise LogError(f"{log}: ft_tare: the window {t[window][0]:.2f}-{t[window][-1]:.2f} s has no frames "
                       "with both F/T and odometry recorded")
    bias = residual[use].mean(0)
    tared = residual[use, :3] - bias[:3]
    noise = float(np.sqrt((tared ** 2).mean()))
    return {"method": spec if spec == "auto" else "window", "window_s": [float(t[window][0]), float(t[window][-1])],
            "bias": [float(v) for v in bias], "noise_n": noise,
            "threshold_n": float(max(contact_threshold, NOISE_K * noise)), **({"note": note} if note else {})}
