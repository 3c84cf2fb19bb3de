"""One batch of wall-sliding episodes: randomisation, reference, sensing, control, reward.

This is the single implementation of everything that happens around the physics.
Both the dm_control task (a batch of one, physics stepped by dm_control) and the
batched stepper (many episodes, physics stepped by MuJoCo's threaded rollout)
drive an :class:`EpisodeBatch`:

    obs = batch.observe(qpos, qvel, sensor_mean)   # after every control period
    ctrl = batch.control(action)                   # before the next one

Each episode draws its randomisation from its own seed, so an episode's
trajectory does not depend on which other episodes share its batch. Each episode has its own
clock (``steps``), so a vector environment can restart one while the others run on
(:meth:`EpisodeBatch.replace_rows`).
"""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from vicdata.config import SimConfig
from vicdata.control import actuator, gains, impedance, reward, rotations
from vicdata.sim.model import sensor_slices
from vicdata.sim.sensors import SensorModel
from vicdata.sim.walls import Grid, Walls, quintic, smoothed
from vicdata.surfaces import Surface

DEPLOYABLE_KEYS = (
    "time", "position", "quaternion", "tip_position", "attitude_rpy", "linear_velocity", "angular_velocity",
    "imu_accel", "imu_gyro", "wrench", "reference_position", "reference_velocity",
    "position_error", "attitude_error", "gains",
)
"""What a real vehicle measures or knows (mocap pose/twist, IMU, F/T, its own reference and gains;
``tip_position`` is the ball centre from the pose and the known pole geometry)."""
PRIVILEGED_KEYS = (
    "privileged_friction", "privileged_normal", "privileged_heights", "privileged_gap",
    "privileged_in_contact", "privileged_contact_force", "privileged_friction_ahead",
)
"""Simulator ground truth for teachers only: friction at the contact point, local surface
normal, surface heights ahead of the tip, geometric tip gap, in-contact flag (gap below
``ContactConfig.in_contact_gap``), the true tip-wall normal contact force [N] (MuJoCo's touch
sensor, mean over the period) and the friction of the patches at the look-ahead points (0, 2,
5, 10 cm ahead of the tip)."""


class StateError(ValueError):
    """A saved state (``load_state_dict``) that does not fit the object it is restored into;
    ``field`` names the entry (a dotted path)."""

    def __init__(self, field: str, problem: str):
        super().__init__(f"{field}: {problem}")
        self.field, self.problem = field, problem


def generator_state(rng: np.random.Generator) -> dict:
    """The state of a PCG64 generator (``np.random.default_rng``) as plain integers."""
    s = rng.bit_generator.state
    return {"state": int(s["state"]["state"]), "inc": int(s["state"]["inc"]), "has_uint32": int(s["has_uint32"]),
            "uinteger": int(s["uinteger"])}


def set_generator_state(rng: np.random.Generator, state: dict, field: str) -> None:
    """Put :func:`generator_state`'s integers back into ``rng`` (of the same kind, made by code)."""
    for key, top in (("state", 2 ** 128), ("inc", 2 ** 128), ("has_uint32", 2), ("uinteger", 2 ** 32)):
        if not 0 <= state[key] < top:
            raise StateError(f"{field}.{key}", f"{state[key]} is outside [0, {top})")
    rng.bit_generator.state = {"bit_generator": rng.bit_generator.state["bit_generator"],
                               "state": {"state": state["state"], "inc": state["inc"]},
                               "has_uint32": state["has_uint32"], "uinteger": state["uinteger"]}


@dataclass
class EpisodeParams:
    """Per-episode randomisation (batch-first)."""

    seed: np.ndarray
    mass: np.ndarray          # (B,) true mass [kg]
    inertia: np.ndarray       # (B, 3) true principal inertia
    com_offset: np.ndarray    # (B, 3) true CoM offset [m]
    delay_steps: np.ndarray   # (B,) actuation delay [control periods]
    force_limit: np.ndarray   # (B,)
    torque_limit: np.ndarray  # (B,)
    map_error: np.ndarray     # (B,) surface-map error along the normal [m]
    friction_scale: np.ndarray  # (B,) factor on every patch friction of the episode
    contact_stiffness: np.ndarray  # (B,) tip contact stiffness [N/m]
    contact_damping: np.ndarray    # (B,) tip contact damping [N s/m]


def sample_params(seeds: np.ndarray, cfg: SimConfig) -> EpisodeParams:
    """Draw each episode's randomisation from ``np.random.default_rng(seed)``."""
    rz, veh, act, con = cfg.randomisation, cfg.vehicle, cfg.actuator, cfg.contact
    dt = cfg.task.control_dt
    rows = []
    for seed in seeds:
        rng = np.random.default_rng([int(seed), 0x5EED])
        u = rng.uniform(-1.0, 1.0, size=10)
        if rz.enabled:
            delay = rng.uniform(*rz.delay_s)
            rows.append((veh.mass * (1 + rz.mass_rel * u[0]),
                         np.array(veh.inertia) * (1 + rz.inertia_rel * u[1:4]),
                         rz.com_offset * u[4:7], int(round(delay / dt)),
                         act.force_limit * (1 + rz.saturation_rel * u[7]),
                         act.torque_limit * (1 + rz.saturation_rel * u[8]),
                         rz.map_error * float(rng.standard_normal()), 1.0 + rz.friction_rel * u[9]))
            # drawn after every earlier draw, so adding them left those unchanged
            c = rng.uniform(-1.0, 1.0, size=2)
            rows[-1] += (con.stiffness * (1 + rz.contact_stiffness_rel * c[0]),
                         con.damping * (1 + rz.contact_damping_rel * c[1]))
        else:
            rows.append((veh.mass, np.array(veh.inertia), np.zeros(3), int(round(act.delay_s / dt)),
                         act.force_limit, act.torque_limit, 0.0, 1.0, con.stiffness, con.damping))
    cols = list(zip(*rows))
    return EpisodeParams(seed=np.asarray(seeds), mass=np.array(cols[0]), inertia=np.stack(cols[1]),
                         com_offset=np.stack(cols[2]), delay_steps=np.array(cols[3], dtype=int),
                         force_limit=np.array(cols[4]), torque_limit=np.array(cols[5]),
                         map_error=np.array(cols[6]), friction_scale=np.array(cols[7]),
                         contact_stiffness=np.array(cols[8]), contact_damping=np.array(cols[9]))


@dataclass(frozen=True)
class Layout:
    """Array sizes shared by every batch of a vector environment, so that rows of one batch can
    replace rows of another: patches per wall, sampled path length [m], delay-line length."""

    patches: int
    length: float
    delay_capacity: int

    @classmethod
    def for_surfaces(cls, surfaces: list[Surface], cfg: SimConfig) -> "Layout":
        rz, dt = cfg.randomisation, cfg.task.control_dt
        longest = max(rz.delay_s[1], cfg.actuator.delay_s) if rz.enabled else cfg.actuator.delay_s
        return cls(patches=max(len(s.patches) for s in surfaces), length=max(s.length for s in surfaces),
                   delay_capacity=int(round(longest / dt)) + 1)


class EpisodeBatch:
    """State and math of B episodes around the physics (see module docstring)."""

    def __init__(self, surfaces: list[Surface], seeds, cfg: SimConfig, layout: Layout | None = None):
        seeds = np.atleast_1d(np.asarray(seeds, dtype=np.int64))
        if len(surfaces) != len(seeds):
            raise ValueError(f"{len(surfaces)} surfaces for {len(seeds)} seeds")
        self.cfg, self.surfaces, self.size = cfg, surfaces, len(seeds)
        task, veh = cfg.task, cfg.vehicle
        for s in surfaces:
            s.check_travel(task.travel)
        self.params = sample_params(seeds, cfg)
        # the episode's true surfaces (frictions scaled by its randomisation): physics, the
        # privileged signals and the teacher all see these
        self.surfaces = [s.with_friction_scale(f) for s, f in zip(surfaces, self.params.friction_scale)]
        self.layout = layout
        self.walls = Walls.from_surfaces(self.surfaces, task.start_height,
                                         patches=layout.patches if layout else None,
                                         length=layout.length if layout else None)
        m = smoothed(self.walls.profile, task.map_blend)
        values = m.values + self.params.map_error[:, None]
        self.map = Grid(values, m.s0, m.ds)
        self.map_curv = Grid(np.gradient(np.gradient(values, m.ds, axis=1), m.ds, axis=1), m.s0, m.ds)
        self.map_at_start = self.map.at(np.zeros(1))[0][:, 0]
        self.noise = [np.random.default_rng([int(s), 0x401CE]) for s in seeds]
        b = self.size
        self.nominal_mass = np.full(b, veh.mass)
        self.nominal_inertia = np.tile(np.array(veh.inertia), (b, 1))
        self.tip_arm = veh.pole_length + veh.tip_radius
        self._ref = self.reference_trajectory(np.arange(task.n_steps + 1) * task.control_dt)
        self.pole = np.tile([veh.pole_length, 0.0, 0.0], (b, 1))
        self.limits = np.concatenate([np.repeat(self.params.force_limit[:, None], 3, 1),
                                      np.repeat(self.params.torque_limit[:, None], 3, 1)], -1)
        self.hover = impedance.gravity_feedforward(self.nominal_mass)
        self.applied = np.full((b, 2), 0.5)     # applied normalised gains (k_l, k_a)
        self.prev_action = np.full((b, 2), 0.5)
        self.last_action = self.prev_action.copy()
        self.delay = actuator.DelayLine(self.params.delay_steps,
                                        size=layout.delay_capacity if layout else None)
        act = cfg.actuator
        if act.model not in ("delay", "lag"):
            raise ValueError(f"actuator.model {act.model!r}: expected 'delay' or 'lag'")
        self._lag = np.zeros((b, 6)) if act.model == "lag" else None
        self._lag_alpha = 1.0 - float(np.exp(-task.control_dt / act.lag_s)) if act.model == "lag" else 1.0
        self._lag_max = np.array([act.force_rate] * 3 + [act.torque_rate] * 3) * task.control_dt
        self.steps = np.zeros(b, dtype=np.int64)
        """Control steps taken by each episode (its clock: time = steps * control_dt)."""
        self._rows = np.arange(b)
        self.obs: dict[str, np.ndarray] | None = None
        self.last_wrench = self.hover.copy()
        sl = sensor_slices()
        self._ft = np.r_[sl["ft_force"], sl["ft_torque"]]
        self._accel, self._gyro, self._touch = sl["imu_accel"], sl["imu_gyro"], sl["tip_touch"]
        self.sensors = SensorModel.of(task)
        shake = [np.random.default_rng([int(s), 0x71B]) for s in seeds]
        self._vib_phase = np.array([r.uniform(0.0, 2 * np.pi) for r in shake])
        self._ft_bias = np.zeros((b, 3))
        self._shake = shake

    # -- reference -------------------------------------------------------------------------
    def slide_coordinate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Reference path coordinate s, its rate and acceleration at times t (T,)."""
        task = self.cfg.task
        tau = np.maximum(t - task.slide_start_s, 0.0)
        v, ramp = task.slide_speed, task.slide_ramp_s
        ramping = tau < ramp
        s = np.where(ramping, 0.5 * v * tau * tau / ramp, v * (tau - 0.5 * ramp))
        sd = np.where(ramping, v * tau / ramp, v)
        sdd = np.where(ramping & (tau > 0), v / ramp, 0.0)
        return s, sd, sdd

    def reference_trajectory(self, t: np.ndarray) -> np.ndarray:
        """Body position / feed-forward velocity / acceleration / rate of the position reference
        (4, B, T, 3) at times t (T,); the attitude reference is level. The rate is the position
        reference's time derivative (the observation's ``reference_velocity``, as a flight log's
        set point stream gives it); the feed-forward velocity equals it except during the press.

        Free flight at ``start_gap`` from the mapped surface, a quintic approach that brings the
        tip to the mapped surface at rest (a soft landing: no impact bounce), a quasi-static quintic
        press of the set point to ``penetration`` behind it over ``press_s``, a hold, then sliding up at ``slide_speed`` while the
        normal set point follows the (smoothed, imperfect) map. A function of time and the map
        only, so it is computed once per episode for every control step."""
        task, b = self.cfg.task, self.size
        s, sd, sdd = self.slide_coordinate(t)
        ref = np.zeros((4, b, len(t), 3))
        pos, vel, acc, rate = ref
        blend, dblend, ddblend = quintic((t - task.hover_s) / task.approach_s)
        touch = task.hover_s + task.approach_s
        press, dpress, _ = quintic((t - touch) / task.press_s)
        span, pen = task.start_gap, task.penetration
        surface, slope = self.map.at(s)
        curv = self.map_curv.at(s)[0]
        approach = t < touch
        settle = (t >= touch) & (t < task.slide_start_s)
        start = self.map_at_start[:, None]
        pos[..., 0] = np.where(approach, (-task.start_gap - self.tip_arm + span * blend) - start,
                               np.where(settle, (pen * press - self.tip_arm) - start, (pen - self.tip_arm) - surface))
        # the press is quasi-static: the set point moves into the wall, which the tip cannot
        # follow, so its rate is not fed forward (D v_ref would push the tip at the press speed)
        vel[..., 0] = np.where(approach, span * dblend / task.approach_s, np.where(settle, 0.0, -sd * slope))
        acc[..., 0] = np.where(approach, span * ddblend / task.approach_s ** 2,
                               np.where(settle, 0.0, -(sd * sd) * curv - sdd * slope))
        pos[..., 2] = task.start_height + s
        vel[..., 2], acc[..., 2] = sd, sdd
        rate[:] = vel
        rate[..., 0] = np.where(settle, pen * dpress / task.press_s, vel[..., 0])
        return ref

    @property
    def step_index(self) -> int:
        """The control step of a batch whose episodes share the clock (all started together)."""
        if np.any(self.steps != self.steps[0]):
            raise RuntimeError("the episodes of this batch are at different steps; use .steps")
        return int(self.steps[0])

    def reference(self, step) -> dict[str, np.ndarray]:
        """The reference (B, 3) at control step ``step`` (one for all, or one per episode)."""
        k = np.minimum(step, self._ref.shape[2] - 1)
        if np.ndim(k) == 0:
            k = np.full(self.size, k, dtype=np.intp)
        r = self._ref[:, self._rows, k]
        return {"position": r[0], "velocity": r[1], "acceleration": r[2], "rate": r[3]}

    def initial_state(self) -> tuple[np.ndarray, np.ndarray]:
        """Initial qpos (B, 7) and qvel (B, 6): the reference plus the configured offsets."""
        task = self.cfg.task
        ref = self.reference(0)
        qpos = np.zeros((self.size, 7))
        qpos[:, :3] = ref["position"] + np.array(task.init_position_offset)
        qpos[:, 3:] = rotations.euler_to_quat(
            np.tile(np.deg2rad(task.init_attitude_offset_deg), (self.size, 1)))
        return qpos, np.zeros((self.size, 6))

    # -- sensing ---------------------------------------------------------------------------
    def observe(self, qpos: np.ndarray, qvel: np.ndarray, sensor_mean: np.ndarray) -> dict[str, np.ndarray]:
        """The observation (B, ...) at the current control step from the physics state and the
        sensors averaged over the control period just finished."""
        task = self.cfg.task
        t = self.steps * task.control_dt                                  # (B,) each episode's clock
        q = qpos[:, 3:7]
        quat = q / np.sqrt((q * q).sum(-1, keepdims=True))
        R = rotations.quat_to_mat(quat)
        ref = self.reference(self.steps)
        wrench = sensor_mean[:, self._ft]
        accel, gyro = sensor_mean[:, self._accel].copy(), sensor_mean[:, self._gyro].copy()
        sm = self.sensors       # the sensor model (vicdata.sim.sensors), each episode's own draws
        white = np.stack([rng.standard_normal((4, 3)) for rng in self.noise], 1) if sm.white else None
        if sm.vibrating:
            self._ft_bias += sm.bias_steps(task.control_dt, np.stack([r.standard_normal(3) for r in self._shake]))
        sm.apply(wrench, accel, gyro, sm.phase(t, self._vib_phase), self._ft_bias, white)
        position = qpos[:, :3].copy()
        ball = position + rotations.rotate(R, self.pole)
        contact = self.walls.tip_contact(ball, self.cfg.vehicle.tip_radius)
        gap = contact["gap"][:, None]
        heights_ahead, friction_ahead = self.walls.ahead(ball[:, 2] - task.start_height)
        obs = {
            "time": t[:, None],
            "position": position,
            "quaternion": quat,
            "tip_position": ball,
            "attitude_rpy": rotations.mat_to_euler(R),
            "linear_velocity": qvel[:, :3].copy(),
            "angular_velocity": qvel[:, 3:6].copy(),
            "imu_accel": accel,
            "imu_gyro": gyro,
            "wrench": wrench,
            "reference_position": ref["position"],
            "reference_velocity": ref["rate"],
            "position_error": position - ref["position"],
            "attitude_error": rotations.quat_to_rotvec(quat),   # the attitude reference is level
            "gains": self.applied.copy(),
            "privileged_friction": contact["friction"][:, None],
            "privileged_normal": contact["normal"],
            "privileged_heights": heights_ahead,
            "privileged_friction_ahead": friction_ahead,
            "privileged_gap": gap,
            "privileged_in_contact": (gap < self.cfg.contact.in_contact_gap).astype(np.float64),
            "privileged_contact_force": sensor_mean[:, self._touch].copy(),
        }
        self._ref_acc, self._ref_vel = ref["acceleration"], ref["velocity"]
        self.obs = obs
        return obs

    def tip_path(self, qpos: np.ndarray | None = None) -> np.ndarray:
        """Path coordinate s (B,) of the tip: from the last observation, or (before the first)
        the vehicle's height in ``qpos`` — where the wall's patches around the tip are placed."""
        if self.obs is None:
            return np.asarray(qpos)[:, 2] - self.cfg.task.start_height
        return self.obs["tip_position"][:, 2] - self.cfg.task.start_height

    # -- control ---------------------------------------------------------------------------
    def control(self, action: np.ndarray, applied: np.ndarray | None = None) -> np.ndarray:
        """Policy action (B, 2) in [0, 1] -> the wrench (B, 6) applied during the next period.

        ``applied``: the normalised gains (B, 2) a policy that runs its own safety layer (an export)
        applies; the controller takes them instead of filtering ``action`` (a non-finite value
        holds the gains, the rest is clipped to [0, 1])."""
        if self.obs is None:
            raise RuntimeError("observe() must be called before control()")
        action = np.asarray(action, dtype=np.float64).reshape(self.size, 2)
        obs, cfg = self.obs, self.cfg
        if applied is None:
            self.applied = gains.filter_gains(self.applied, action, cfg.controller, cfg.task.control_dt)
        else:
            applied = np.asarray(applied, dtype=np.float64).reshape(self.size, 2)
            self.applied = np.clip(np.where(np.isfinite(applied), applied, self.applied), 0.0, 1.0)
        fb = impedance.impedance_wrench(
            self.applied, obs["position_error"], obs["linear_velocity"] - self._ref_vel,
            self._ref_acc, obs["attitude_error"], obs["angular_velocity"],
            self.nominal_mass, self.nominal_inertia, cfg.controller)
        fb = actuator.saturate(fb, self.limits)
        if self._lag is None:
            applied = self.delay.push(fb) + self.hover
        else:
            self._lag = actuator.lag_step(self._lag, fb, self._lag_alpha, self._lag_max)
            applied = self._lag + self.hover
        self.last_wrench = applied
        self.last_action = np.minimum(np.maximum(action, 0.0), 1.0)
        first = self.steps == 0
        if first.any():
            # the first action has no predecessor: the smoothness term starts at the second
            # (otherwise every controller pays once for differing from an arbitrary start)
            self.prev_action = np.where(first[:, None], self.last_action, self.prev_action)
        self.steps += 1
        return applied

    # -- outcome ---------------------------------------------------------------------------
    def reward(self, obs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Reward terms (B,) for reaching ``obs``; the gap term counts once contact is commanded."""
        task = self.cfg.task
        sliding = obs["time"][:, 0] >= task.slide_start_s
        # contact is priced through the slide (as the contact metrics count it): before it, the
        # map error alone decides how far the tip is from the wall while the set point presses in
        gap = np.where(sliding, obs["privileged_gap"][:, 0], 0.0)
        force = np.where(sliding, obs["privileged_contact_force"][:, 0], np.nan)
        # e_p: the tangential tracking error (lateral, sliding); along the normal the reference is
        # penetration behind the wall by design, and d (the gap) is the normal term
        terms = reward.reward_terms(obs["attitude_error"], obs["position_error"][:, 1:], gap,
                                    obs["angular_velocity"], self.last_action, self.prev_action,
                                    self.cfg.reward, contact_force=force)
        self.prev_action = self.last_action
        return terms

    def unstable(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        """(B,) True where the episode must terminate: tilt, rate or workspace limit, or NaN."""
        term = self.cfg.termination
        tilt = np.abs(obs["attitude_rpy"][:, :2]).max(-1)
        rate2 = (obs["angular_velocity"] ** 2).sum(-1)
        dist2 = (obs["position_error"] ** 2).sum(-1)
        bad = ~np.isfinite(obs["position"].sum(-1) + obs["wrench"].sum(-1))
        return bad | (tilt > np.deg2rad(term.max_tilt_deg)) | (rate2 > term.max_rate ** 2) | \
            (dist2 > term.max_position_error ** 2)

    # -- saving and restoring ------------------------------------------------------------------
    _STATE_ARRAYS = ("applied", "prev_action", "last_action", "_lag", "steps", "last_wrench", "_ft_bias",
                     "_ref_acc", "_ref_vel")
    """What changes as the episodes run (beside the observation, the delay line and the noise
    generators); everything else is drawn from the episodes' seeds and walls."""

    def state_dict(self) -> dict:
        """The batch's mutable state as plain data (arrays, numbers, dicts, lists): a batch built
        anew for the same walls and seeds and given this state with :meth:`load_state_dict` runs on
        exactly as this one does."""
        out = {name: None if getattr(self, name, None) is None else getattr(self, name).copy()
               for name in self._STATE_ARRAYS}
        out["obs"] = None if self.obs is None else {k: v.copy() for k, v in self.obs.items()}
        out["delay"] = self.delay.state_dict()
        out["noise"] = [generator_state(r) for r in self.noise]
        out["shake"] = [generator_state(r) for r in self._shake]
        return out

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict` into a batch built for the same walls and seeds (the arrays'
        shapes and kinds are those this batch holds: the caller checks them)."""
        steps = state["steps"]
        if steps.min(initial=0) < 0 or steps.max(initial=0) > self.cfg.task.n_steps:
            raise StateError("steps", f"{steps.tolist()} outside [0, {self.cfg.task.n_steps}] (the episode length)")
        if state["delay"]["t"] < 0:
            raise StateError("delay.t", f"{state['delay']['t']} is negative")
        for name in self._STATE_ARRAYS:
            if state[name] is not None:
                setattr(self, name, np.array(state[name]))
        keys = state["obs"] if self.obs is None else self.obs
        self.obs = None if state["obs"] is None else {k: np.array(state["obs"][k]) for k in keys}
        self.delay.load_state_dict(state["delay"])
        for name, rngs in (("noise", self.noise), ("shake", self._shake)):
            for i, (rng, saved) in enumerate(zip(rngs, state[name])):
                set_generator_state(rng, saved, f"{name}[{i}]")

    # -- restarting episodes -----------------------------------------------------------------
    _ROW_ARRAYS = ("map_at_start", "nominal_mass", "nominal_inertia", "_ref", "pole", "limits", "hover",
                   "applied", "prev_action", "last_action", "_lag", "steps", "last_wrench", "_vib_phase",
                   "_ft_bias", "_ref_acc", "_ref_vel")
    _ROW_LISTS = ("surfaces", "noise", "_shake")

    def replace_rows(self, rows, fresh: "EpisodeBatch") -> None:
        """Restart the episodes ``rows`` (R,) as the R episodes of ``fresh``, a new batch built with
        the same ``layout`` and already observed once (its initial observation): every per-episode
        array, generator and the observation rows are copied, the other episodes run on untouched."""
        rows = np.asarray(rows, dtype=np.intp)
        if self.layout is None or fresh.layout != self.layout:
            raise ValueError("replace_rows needs two batches built with the same Layout")
        if fresh.obs is None or len(rows) != fresh.size:
            raise ValueError(f"replace_rows: {len(rows)} rows for a fresh batch of {fresh.size} observed episodes")
        for name in self._ROW_ARRAYS:
            mine = getattr(self, name)
            if name == "_ref":
                mine[:, rows] = fresh._ref
            elif mine is not None:
                mine[rows] = getattr(fresh, name)
        for name in self._ROW_LISTS:
            mine, theirs = getattr(self, name), getattr(fresh, name)
            for r, item in zip(rows, theirs):
                mine[r] = item
        for f in fields(self.params):
            getattr(self.params, f.name)[rows] = getattr(fresh.params, f.name)
        self.walls.replace_rows(rows, fresh.walls)
        for grid in ("map", "map_curv"):
            getattr(self, grid).values[rows] = getattr(fresh, grid).values
        self.delay.replace_rows(rows, fresh.delay)
        for key, value in self.obs.items():
            value[rows] = fresh.obs[key]
