"""``vicdata synth-flights``: flight-like MCAP logs from a higher-fidelity model than training.

No real flights are available to the project, so these logs stand in for them. Differences
from the training sim: the actuator is a first-order lag with rate limits (no pure delay);
IMU and F/T carry rotor vibration (a sinusoid plus white noise) and the F/T a random-walk
bias; motion capture has timestamp jitter and dropouts; each topic's header clock has its own
offset and the recorder adds transport latency; topics come at realistic rates (odometry
100 Hz, IMU 200 Hz, F/T 500 Hz, reference 100 Hz, gains 50 Hz, surface 10 Hz). Physics is
stepped at 1 kHz and every substep is sampled.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from mcap_ros2.writer import Writer

from vicdata import outputs
from vicdata.config import SimConfig
from vicdata.data.publish import staged_dataset
from vicdata.control.rotations import euler_to_quat, mat_to_euler, quat_mul, quat_to_mat, rpy_deg_to_mat
from vicdata.flight import ros_messages as ros
from vicdata.flight.frames import BODY_FRAMES, to_enu_flu
from vicdata.flight.mapping import DATATYPES, DEFAULT
from vicdata.policies.factory import parse_policy
from vicdata.sim.batched import run_batch
from vicdata.sim.model import sensor_slices
from vicdata.sim.sensors import FLIGHT_LIKE_ACTUATOR, FLIGHT_LIKE_SENSORS, SensorModel
from vicdata.surfaces import load_surfaces
import dataclasses
import yaml
from vicdata.errors import VicdataError
from vicdata.generate import episode_seed

BASE_TIME = 1_750_000_000.0


@dataclass(frozen=True)
class FlightModel:
    """The flight-like model's imperfections (all in SI units)."""

    rates_hz: dict = field(default_factory=lambda: {"odometry": 100, "imu": 200, "wrench": 500,
                                                    "reference": 100, "gains": 50, "surface": 10})
    clock_offsets_s: dict = field(default_factory=lambda: {"odometry": 0.0, "imu": 0.0032, "wrench": -0.0075,
                                                           "reference": 0.0, "surface": 0.0})
    latency_s: tuple = (0.0005, 0.003)
    mocap_jitter_s: float = 0.0008
    mocap_noise_m: float = 0.0003
    mocap_dropouts: int = 2
    dropout_s: tuple = (0.08, 0.2)
    sensors: SensorModel = FLIGHT_LIKE_SENSORS
    """IMU and F/T noise, vibration and bias drift (the simulator's sensor model), at every sample."""
    actuator: dict = field(default_factory=lambda: dict(FLIGHT_LIKE_ACTUATOR))


@dataclass(frozen=True)
class Convention:
    """How a rig names, frames, dates and scales what it records (``vicdata``: the default
    mapping's layout). A log written in a convention is ingested with :meth:`mapping`."""

    name: str = "vicdata"
    topics: dict = field(default_factory=lambda: dict(DEFAULT["topics"]))
    world_yaw_deg: float = 0.0
    """The motion-capture world frame is the wall frame turned by this yaw and shifted by
    ``world_offset`` (odometry, reference and surface poses are published in it)."""
    world_offset: tuple = (0.0, 0.0, 0.0)
    world_pitch_deg: float = 0.0
    """The motion-capture world is also pitched by this (its z is then not up)."""
    surface_rpy_deg: tuple = (0.0, 0.0, 0.0)
    """Orientation of the surface pose's frame in the wall frame (the mapping's surface_mount is
    its inverse)."""
    ft_rpy_deg: tuple = (0.0, 0.0, 0.0)
    """The F/T sensor's axes in body axes, and its origin from the pole root (body axes) [m]."""
    ft_translation: tuple = (0.0, 0.0, 0.0)
    ft_bias: tuple = (0.0,) * 6
    """Constant bias in the sensor's axes [N, N m] (on top of the model's random walk)."""
    ft_bias_walk: float | None = None
    """The bias's random walk [N/sqrt(s)] (None: the model's 0.03, a harsh drift of ~0.1 N in
    10 s that no single free-flight tare can follow)."""
    ft_clock_offset_s: float | None = None
    """The F/T header clock's offset from motion capture (None: the model's)."""
    gains_physical: bool = False
    """Gains published in N/m and N m/rad instead of normalised."""
    mocap_dropouts: int | None = None
    dropout_s: tuple | None = None
    world_frame: str = "enu"
    """``ned``: poses published in NED (PX4), the ENU world above turned (``vicdata.flight.frames``)."""
    body_frame: str = "flu"
    """``frd``: the odometry child, twist and IMU in FRD (PX4)."""
    frame_ids: tuple = ("world", "body")
    """The odometry's header frame id and child frame id (the IMU's header frame is the child)."""
    log_gains: bool = True
    """False: no gains topic (a rig with constant gains; fly it with ``constant:KL,KA``)."""

    def mapping(self) -> dict:
        """The ingest mapping that reads this convention (the default mapping's other keys)."""
        R_mount = BODY_FRAMES[self.body_frame] @ rpy_deg_to_mat(self.ft_rpy_deg)    # in the rig's body frame
        out = {"topics": dict(self.topics),
               "surface_mount": {"rpy_deg": [round(float(v), 9) for v in _inverse_rpy(self.surface_rpy_deg)]},
               "ft_mount": {"rpy_deg": [round(float(v), 9) for v in np.rad2deg(mat_to_euler(R_mount[None])[0])],
                            "translation": [float(v) for v in BODY_FRAMES[self.body_frame] @ self.ft_translation]},
               "ft_tare": "auto",
               "gains_units": "physical" if self.gains_physical else "normalised"}
        if self.world_frame != "enu" or self.body_frame != "flu":
            out.update(world_frame=self.world_frame, body_frame=self.body_frame)
        if not self.log_gains:
            out["topics"].pop("gains", None)
        return out


def _inverse_rpy(rpy_deg) -> np.ndarray:
    return np.rad2deg(mat_to_euler(rpy_deg_to_mat(rpy_deg).T[None])[0])


CONVENTIONS = {
    "vicdata": Convention(),
    "rig-b": Convention(
        name="rig-b",
        topics={"odometry": "/rig/odom", "imu": "/rig/imu/data", "wrench": "/rig/ft_sensor/wrench",
                "reference": "/rig/setpoint_pose", "gains": "/rig/impedance/gains", "surface": "/mocap/wall/pose"},
        world_yaw_deg=30.0, world_offset=(1.2, -0.4, 0.1),
        surface_rpy_deg=(0.0, -90.0, 0.0),         # the wall's mocap body: x up, z out of the wall
        ft_rpy_deg=(180.0, 0.0, 90.0), ft_translation=(0.0, 0.0, 0.03),
        ft_bias=(0.8, -0.5, 1.2, 0.02, -0.01, 0.03), ft_bias_walk=0.002, ft_clock_offset_s=-0.85,
        gains_physical=True, mocap_dropouts=1, dropout_s=(0.25, 0.25)),
    "px4": Convention(
        name="px4",
        topics={"odometry": "/fmu/out/odometry", "imu": "/fmu/out/imu", "wrench": "/ft_sensor/wrench",
                "reference": "/fmu/in/setpoint_pose", "gains": "/impedance/gains", "surface": "/mocap/wall/pose"},
        world_frame="ned", body_frame="frd", frame_ids=("odom_ned", "base_link_frd"),
        ft_rpy_deg=(0.0, 90.0, 0.0), ft_translation=(0.0, 0.0, 0.02), ft_bias_walk=0.002),
}
"""Named conventions for ``vicdata synth-flights --convention``. ``px4``: a PX4-based rig (odometry,
setpoint and motion capture in NED, body and IMU in FRD, as PX4's ROS 2 bridge publishes them)
with its F/T sensor pitched 90 deg (the pole leaves the sensor along its -x axis, not its z),
drifting 0.002 N/sqrt(s).
``rig-b``: a ROS 2 rig whose wall frame in motion capture has x up and z out of the wall, an F/T sensor mounted rotated and
offset with a constant bias (drifting 0.002 N/sqrt(s)) and its own clock, gains in physical
units, one 0.25 s odometry dropout."""


def _flight_config(duration: float, model: FlightModel) -> SimConfig:
    return SimConfig().replace(actuator=dict(model.actuator), task=dict(duration_s=duration))


def synth_flights(out_dir: str | Path, count: int = 3, seed: int = 0, surfaces: str = "eval-3patch",
                  policy: str = "teacher", duration: float = 12.0, model: FlightModel | None = None,
                  convention: str | Convention = "vicdata", overwrite: bool = False) -> list[dict]:
    """Write ``count`` logs ``flight-XX.mcap`` to ``out_dir`` (and, for a convention other than
    ``vicdata``, the mapping that reads them, ``mapping-NAME.yaml``); returns their ground truth.
    Logs vicdata wrote there before are replaced only with ``overwrite`` (:mod:`vicdata.outputs`)."""
    outputs.claim(out_dir, "flight logs", overwrite, inputs=[*surfaces.split("+"), policy])
    if isinstance(convention, Convention):
        conv = convention
    elif convention not in CONVENTIONS:
        raise VicdataError(f"--convention {convention!r}: expected one of {', '.join(CONVENTIONS)}")
    else:
        conv = CONVENTIONS[convention]
    model = model or FlightModel()
    if conv.ft_clock_offset_s is not None:
        model = dataclasses.replace(model, clock_offsets_s={**model.clock_offsets_s, "wrench": conv.ft_clock_offset_s})
    if conv.ft_bias_walk is not None:
        model = dataclasses.replace(model, sensors=dataclasses.replace(model.sensors, ft_bias_walk=conv.ft_bias_walk))
    if conv.mocap_dropouts is not None:
        model = dataclasses.replace(model, mocap_dropouts=conv.mocap_dropouts, dropout_s=conv.dropout_s)
    out_dir = Path(out_dir)
    cfg = _flight_config(duration, model)
    surfs = load_surfaces(surfaces)
    pol = parse_policy(policy)
    captured: list[list] = []

    def on_physics(batch, physics):
        captured.append((physics.substep_state.copy(), physics.substep_sensors.copy(), batch.reference(batch.step_index),
                         batch.applied.copy()))

    seeds = [episode_seed(seed, i) for i in range(count)]
    picks = [surfs[i % len(surfs)] for i in range(count)]
    results = run_batch(picks, seeds, pol, cfg, on_physics=on_physics)
    truths = []
    with staged_dataset(out_dir, kind="flight logs") as final:
        final.mkdir(parents=True)
        for b in range(count):
            truth = _write_log(final / f"flight-{b:02d}.mcap", b, captured, results[b], cfg, model, seeds[b], conv)
            truths.append({**truth, "file": str(out_dir / f"flight-{b:02d}.mcap")})
        if conv.name != "vicdata":
            (final / f"mapping-{conv.name}.yaml").write_text(
                f"# reads the logs synthesised in convention {conv.name} (vicdata synth-flights)\n"
                + yaml.safe_dump(conv.mapping(), sort_keys=False))
    return truths


def _write_log(path: Path, b: int, captured, result, cfg: SimConfig, model: FlightModel, seed: int,
               conv: Convention) -> dict:
    rng = np.random.default_rng([seed, 0xF1])
    dt = cfg.task.physics_dt
    nsub = cfg.task.n_substeps
    steps = result.length
    state = np.concatenate([c[0][b] for c in captured[:steps]])          # (T*nsub, nstate)
    sens = np.concatenate([c[1][b] for c in captured[:steps]])
    ref = np.repeat(np.stack([c[2]["position"][b] for c in captured[:steps]]), nsub, 0)
    gains = np.repeat(np.stack([c[3][b] for c in captured[:steps]]), nsub, 0)
    n = len(state)
    t_true = (np.arange(n) + 1) * dt
    qpos, qvel = state[:, 1:8], state[:, 8:14]
    ft = sens[:, :6].copy()
    accel, gyro = sens[:, 6:9].copy(), sens[:, 9:12].copy()
    # vibration, white noise and a random-walk F/T bias at every sample (the draws in their order)
    sm = model.sensors
    n_accel, n_gyro, n_walk, n_force, n_torque = (rng.standard_normal((n, 3)) for _ in range(5))
    bias = np.cumsum(sm.bias_steps(dt, n_walk), 0)
    sm.apply(ft, accel, gyro, sm.phase(t_true), bias, (n_force, n_torque, n_accel, n_gyro))
    # motion-capture dropouts
    rates = model.rates_hz
    lost = np.zeros(n, dtype=bool)
    for _ in range(model.mocap_dropouts):
        a = rng.uniform(0.2, 0.8) * n
        lost[int(a):int(a + rng.uniform(*model.dropout_s) / dt)] = True
    R = quat_to_mat(qpos[:, 3:7])
    v_body = np.einsum("bji,bj->bi", R, qvel[:, :3])
    # the rig's convention: poses in its motion-capture world, F/T in the sensor's own axes
    q_world = euler_to_quat(np.deg2rad([[0.0, conv.world_pitch_deg, conv.world_yaw_deg]]))[0]
    R_world = quat_to_mat(q_world[None])[0]
    to_world = lambda p: p @ R_world.T + np.array(conv.world_offset)           # noqa: E731
    turn = lambda q: quat_mul(q_world, q)                                     # noqa: E731
    q_surface = turn(euler_to_quat(np.deg2rad(np.array(conv.surface_rpy_deg, dtype=float))[None]))[0]
    R_m = rpy_deg_to_mat(conv.ft_rpy_deg)
    f_sensor = ft[:, :3] @ R_m                                                # R_m^T f, row-wise
    tau_sensor = (ft[:, 3:] - np.cross(np.array(conv.ft_translation), ft[:, :3])) @ R_m
    ft = np.concatenate([f_sensor, tau_sensor], 1) + np.array(conv.ft_bias)
    position, orientation = to_world(qpos[:, :3]), turn(qpos[:, 3:7])
    if conv.gains_physical:
        lo = np.array([cfg.controller.k_l_range[0], cfg.controller.k_a_range[0]])
        hi = np.array([cfg.controller.k_l_range[1], cfg.controller.k_a_range[1]])
        gains = lo + gains * (hi - lo)
    with open(path, "wb") as f:
        w = Writer(f, chunk_size=ros.CHUNK_SIZE)
        topics = {r: t for r, t in conv.topics.items() if conv.log_gains or r != "gains"}
        schemas = {r: w.register_msgdef(DATATYPES[r], ros.msgdef(DATATYPES[r])) for r in topics}
        frames = {"world_frame": conv.world_frame, "body_frame": conv.body_frame}
        publish = lambda role, row: to_enu_flu(role, np.asarray(row, dtype=float)[None], frames)[0]  # noqa: E731 - its own inverse
        world_id, body_id = conv.frame_ids
        events = []
        for role, hz in rates.items():
            if role not in topics:
                continue
            every = int(round(1.0 / (hz * dt)))
            for k in range(every - 1, n, every):
                if role == "odometry" and lost[k]:
                    continue
                events.append((t_true[k], role, k))
        events.sort()
        for t, role, k in events:
            stamp = BASE_TIME + t + model.clock_offsets_s.get(role, 0.0)
            if role == "odometry":
                stamp += model.mocap_jitter_s * rng.standard_normal()
                o = publish("odometry", np.r_[position[k] + model.mocap_noise_m * rng.standard_normal(3),
                                           orientation[k], v_body[k], qvel[k, 3:6]])
                msg = ros.odometry(stamp, o[:3], o[3:7], o[7:10], o[10:13], world_id, body_id)
            elif role == "imu":
                i = publish("imu", np.r_[gyro[k], accel[k]])
                msg = ros.imu(stamp, i[:3], i[3:], frame=body_id)
            elif role == "wrench":
                msg = ros.wrench(stamp, ft[k])
            elif role == "reference":
                r = publish("reference", np.r_[to_world(ref[k][None])[0], q_world])
                msg = ros.pose_stamped(stamp, r[:3], r[3:7], world_id)
            elif role == "gains":
                msg = ros.float_array(gains[k], ["k_l", "k_a"])
            else:
                r = publish("surface", np.r_[to_world(np.zeros((1, 3)))[0], q_surface])
                msg = ros.pose_stamped(stamp, r[:3], r[3:7], world_id)
            log_ns = int(round((BASE_TIME + t + rng.uniform(*model.latency_s)) * 1e9))
            w.write_message(topics[role], schemas[role], msg, log_time=log_ns, publish_time=log_ns)
        w.finish()
    st = result.steps          # friction under the tip at each period's start, held over its substeps
    return {"file": str(path), "seed": seed, "surface": result.surface.name, "t0": BASE_TIME,
            "time": t_true, "position": qpos[:, :3], "quaternion": qpos[:, 3:7], "lost": lost,
            "contact_force": sens[:, sensor_slices()["tip_touch"]][:, 0],
            "friction": np.repeat(st["privileged_friction"][:steps].reshape(steps, -1)[:, 0], nsub)}
