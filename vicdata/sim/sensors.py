"""The sensor model: white noise, rotor vibration and a random-walk F/T force bias.

One definition for both places that corrupt sensor readings: the simulator applies it to each
observation at the control rate (``TaskConfig``'s sensor fields; :mod:`vicdata.sim.episode`),
the synthetic flights to every physics sample of the logged IMU and F/T signals
(:mod:`vicdata.flight.synth`). :data:`FLIGHT_LIKE_SENSORS` and :data:`FLIGHT_LIKE_ACTUATOR` are
the flight-like model, and :data:`FLIGHT_LIKE` the same as simulator overrides (the study's
evaluation sim). Each caller draws the standard normals from its own random stream and passes
them in (the sim: one generator per episode, the flights: one per log).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, fields

import numpy as np

from vicdata.config import ActuatorConfig, TaskConfig

ACCEL_AXES = np.array([0.3, 0.3, 1.0])
"""The accelerometer's vibration amplitude per axis, relative to ``imu_vibration`` (x, y at 0.3 of z)."""
FT_PHASE = 0.7
"""Phase of the F/T's vibration ahead of the IMU's [rad]."""


@dataclass(frozen=True)
class SensorModel:
    """The sensor imperfections (the fields of ``TaskConfig`` of the same names, SI units)."""

    ft_noise: tuple[float, float]
    """Std of white noise on F/T force [N] and torque [N m]."""
    imu_noise: tuple[float, float]
    """Std of white noise on accelerometer [m/s^2] and gyro [rad/s]."""
    vibration_hz: float
    """Rotor vibration frequency [Hz]."""
    ft_vibration: float
    """Rotor vibration amplitude on each F/T force axis [N]."""
    imu_vibration: float
    """Rotor vibration amplitude on the accelerometer's z axis [m/s^2] (``ACCEL_AXES``)."""
    ft_bias_walk: float
    """Random-walk drift of the F/T force bias [N/sqrt(s)]."""

    @classmethod
    def of(cls, task: TaskConfig) -> "SensorModel":
        """The sensor model of a simulator task config."""
        def value(name):
            v = getattr(task, name)
            return tuple(float(x) for x in v) if isinstance(v, (tuple, list)) else float(v)
        return cls(**{f.name: value(f.name) for f in fields(cls)})

    def task_overrides(self) -> dict:
        """The ``task`` overrides that give the simulator this model (the fields that differ from
        the default, noise-free task; tuples as lists, as a config file has them)."""
        base = SensorModel.of(TaskConfig())
        return {f.name: list(v) if isinstance(v, tuple) else v
                for f in fields(self) if (v := getattr(self, f.name)) != getattr(base, f.name)}

    @property
    def white(self) -> bool:
        """Any white noise."""
        return bool(any(self.ft_noise) or any(self.imu_noise))

    @property
    def vibrating(self) -> bool:
        """Any rotor vibration or bias drift."""
        return bool(self.ft_vibration or self.imu_vibration or self.ft_bias_walk)

    def phase(self, t: np.ndarray, offset=0.0) -> np.ndarray:
        """The vibration's phase at times ``t`` [s] (each row's random ``offset`` added) [rad]."""
        return 2 * np.pi * self.vibration_hz * t + offset

    def bias_steps(self, dt: float, normals: np.ndarray) -> np.ndarray:
        """The F/T force bias's random-walk increments over ``dt`` from standard normals (..., 3)."""
        return self.ft_bias_walk * np.sqrt(dt) * normals

    def apply(self, wrench: np.ndarray, accel: np.ndarray, gyro: np.ndarray, phase: np.ndarray,
              bias: np.ndarray, white: tuple | None = None) -> None:
        """Corrupt N readings in place: ``wrench`` (N, 6), ``accel`` and ``gyro`` (N, 3) at the
        vibration ``phase`` (N,) with the F/T force ``bias`` (N, 3) (the random walk's current
        value, from :meth:`bias_steps`). ``white``: standard normals (force, torque, accel, gyro),
        each (N, 3), for the white noise (None: none added)."""
        if white is not None:
            n_force, n_torque, n_accel, n_gyro = white
            wrench[:, :3] += self.ft_noise[0] * n_force
            wrench[:, 3:] += self.ft_noise[1] * n_torque
            accel += self.imu_noise[0] * n_accel
            gyro += self.imu_noise[1] * n_gyro
        if self.vibrating:
            accel += self.imu_vibration * np.sin(phase)[:, None] * ACCEL_AXES
            wrench[:, :3] += bias + self.ft_vibration * np.sin(phase + FT_PHASE)[:, None]


FLIGHT_LIKE_SENSORS = dataclasses.replace(SensorModel.of(TaskConfig()), ft_noise=(0.05, 0.004),
                                          imu_noise=(0.05, 0.004), ft_vibration=0.15, imu_vibration=0.6,
                                          ft_bias_walk=0.03)
"""The flight-like sensors: white F/T and IMU noise, rotor vibration at the task's 87 Hz and a
harsh F/T bias drift (~0.1 N in 10 s, more than one free-flight tare can follow)."""
FLIGHT_LIKE_ACTUATOR = {"model": "lag", **{k: getattr(ActuatorConfig(), k) for k in ("lag_s", "force_rate", "torque_rate")}}
"""The flight-like actuator: ``ActuatorConfig``'s first-order lag with rate limits, no pure delay."""
FLIGHT_LIKE = {"actuator": dict(FLIGHT_LIKE_ACTUATOR), "task": FLIGHT_LIKE_SENSORS.task_overrides()}
"""The flight-like model of ``vicdata synth-flights`` as simulator overrides."""
