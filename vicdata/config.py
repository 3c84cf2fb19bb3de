"""Physical and numerical constants of the simulation, in one place.

Every number the simulator, controller or actuator uses lives in one of these
frozen dataclasses; code never carries physical literals. ``SimConfig.to_dict`` /
``SimConfig.from_dict`` make the whole configuration data that is saved beside
every artefact (datasets, models, evaluations).
"""
from __future__ import annotations

import dataclasses
import math
import re
import typing
from dataclasses import dataclass, field
from typing import Any, ClassVar

from vicdata import documents
from vicdata.errors import VicdataError


class ConfigError(VicdataError):
    """A configuration value or key is invalid; the message names it."""


SEED = "[0, 2147483647]"
COUNT = "[1, 1000000]"
"""Ranges every config shares: a seed (numpy's 32-bit), a count of episodes or rounds."""

_BOUND = r"\s*(-?inf|-?[\d.]+(?:e[+-]?\d+)?)\s*"
_RULE = re.compile(rf"^(?:(>=|>|<=|<){_BOUND}|([\[(]){_BOUND},{_BOUND}([\])])|(finite))$")


def parse_range(rule: str) -> tuple[float, bool, float, bool]:
    """``"[1, 1000]"`` -> (1, closed, 1000, closed); ``"> 0"`` -> (0, open, inf, open);
    ``"finite"`` -> (-inf, open, inf, open)."""
    m = _RULE.match(rule.strip())
    if m is None:
        raise ValueError(f"{rule!r} is not a range ('>= A', '> A', '[A, B]', '(A, B]', 'finite')")
    if m.group(7):
        return -math.inf, False, math.inf, False
    if m.group(1):
        op, bound = m.group(1), float(m.group(2))
        if op in (">=", ">"):
            return bound, op == ">=", math.inf, False
        return -math.inf, False, bound, op == "<="
    return float(m.group(4)), m.group(3) == "[", float(m.group(5)), m.group(6) == "]"


def _bound(v: float) -> str:
    """A bound as written: 2147483647, 1e+10, 0.5."""
    if v == int(v) and not (abs(v) >= 1e7 and str(int(abs(v))).rstrip("0") in "123456789"):
        return str(int(v))
    return f"{v:g}"


def describe_range(rule: str) -> str:
    lo, lo_closed, hi, hi_closed = parse_range(rule)
    if math.isinf(lo) and math.isinf(hi):
        return "a finite number"
    if math.isinf(hi):
        return f"{'>=' if lo_closed else '>'} {_bound(lo)}"
    return f"in {'[' if lo_closed else '('}{_bound(lo)}, {_bound(hi)}{']' if hi_closed else ')'}"


def in_range(x: Any, rule: str) -> bool:
    lo, lo_closed, hi, hi_closed = parse_range(rule)
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
        return False
    return (x >= lo if lo_closed else x > lo) and (x <= hi if hi_closed else x < hi)


class RangeError(ConfigError):
    """A field of a config (a section of ``SimConfig``, a mapping's key...) outside its range, or
    breaking a rule that ties it to another field. ``owner`` is the dataclass, ``key`` the field and
    ``detail`` what is wrong with it; :func:`relocate` names the document and key path instead."""

    def __init__(self, owner: type, key: str, detail: str):
        self.owner, self.key, self.detail = owner, key, detail
        super().__init__(f"{owner.__name__}.{key}: {detail}")


def _shown(value: Any) -> str:
    if isinstance(value, tuple):
        return "[" + ", ".join(_shown(v) for v in value) + "]"
    return f"{value:g}" if isinstance(value, float) else repr(value)


def range_detail(value: Any, rule: str) -> str:
    """``expected a number in [0, 1), got 5``: what a field outside ``rule`` is told."""
    what = describe_range(rule)
    if isinstance(value, tuple):
        expected = "finite numbers" if what == "a finite number" else f"{len(value)} numbers {what}"
    else:
        expected = what if what == "a finite number" else f"a number {what}"
    return f"expected {expected}, got {_shown(value)}"


def check_fields(config: Any) -> None:
    """Refuse a field of ``config`` outside its range in ``type(config).ranges`` (a tuple's every
    item; None passes) with a :class:`RangeError`: the ranges of the simulation's sections and of
    the ingest mapping, declared once as data beside the fields."""
    for name, rule in type(config).ranges.items():
        value = getattr(config, name)
        if value is None:
            continue
        if isinstance(value, list):              # a sequence given in Python, as the tuple it stands for
            value = tuple(value)
        if not all(in_range(x, rule) for x in (value if isinstance(value, tuple) else (value,))):
            raise RangeError(type(config), name, range_detail(value, rule))


def ordered(config: Any, name: str, strict: bool = False) -> None:
    """The cross-field rule of a ``[low, high]`` pair: low <= high (``strict``: low < high)."""
    lo, hi = getattr(config, name)
    if lo > hi or (strict and lo == hi):
        raise RangeError(type(config), name, f"expected [low, high] with low {'<' if strict else '<='} high, "
                                             f"got {_shown((lo, hi))}")


def _path_of(root: type, owner: type, prefix: str = "") -> str | None:
    """The key path of the nested dataclass ``owner`` inside ``root`` (``tool``, ``task``)."""
    if owner is root:
        return prefix
    for name, tp in typing.get_type_hints(root).items():
        if dataclasses.is_dataclass(tp) and name in {f.name for f in dataclasses.fields(root)}:
            found = _path_of(tp, owner, f"{prefix}.{name}" if prefix else name)
            if found is not None:
                return found
    return None


def relocate(exc: RangeError, root: type, source: str, path: str, error: type[VicdataError]) -> VicdataError:
    """``exc`` as a one-line ``error`` that names the document (``source``) and the key path
    below ``path`` (``--sim: randomisation.friction_rel: expected a number in [0, 1), got 5``)."""
    inner = _path_of(root, exc.owner)
    key = ".".join(p for p in (path, inner, exc.key) if p) if inner is not None else exc.key
    return error(f"{documents.at(source, key)}: {exc.detail}")


def check_ranges(config: Any, **rules: str) -> None:
    """Refuse a field of ``config`` outside its range (a tuple's every item; None passes): the
    rules are :func:`parse_range`'s. Configs call it from ``__post_init__`` with their ``ranges``,
    so the command line, the Python API and the study say the same thing."""
    for name, rule in rules.items():
        value = getattr(config, name)
        if value is None:
            continue
        for x in value if isinstance(value, tuple) else (value,):
            if not in_range(x, rule):
                shown = ",".join(map(str, value)) if isinstance(value, tuple) else value
                raise ConfigError(f"--{name.replace('_', '-')} {shown}: must be {describe_range(rule)} "
                                  f"({type(config).__name__}.{name})")


@dataclass(frozen=True)
class VehicleConfig:
    """The omnidirectional vehicle: one rigid body with a pole and a ball tip."""

    mass: float = 4.5
    """Total mass [kg] (body + pole + ball)."""
    inertia: tuple[float, float, float] = (0.07, 0.045, 0.105)
    """Principal inertia about the CoM [kg m^2], body axes x (towards the wall), y (pitch), z."""
    pole_length: float = 0.6
    """Distance from the CoM to the centre of the ball tip along body x [m] (the lever arm)."""
    tip_radius: float = 0.02
    """Ball (ping-pong ball) radius [m]."""
    tool_mass: float = 0.005
    """Mass of pole + ball [kg]; it sits outboard of the F/T sensor and is gravity-compensated."""
    sensor_offset: float = 0.15
    """Distance from the CoM to the force-torque sensor along body x [m] (pole root)."""

    ranges: ClassVar[dict[str, str]] = dict(mass="(0, 1000]", inertia="(0, 1000]", pole_length="(0, 10]",
                                            tip_radius="(0, 1]", tool_mass="[0, 100]", sensor_offset="[0, 10]")
    """Each numeric field's range (:func:`parse_range`), checked at construction."""

    def __post_init__(self):
        check_fields(self)
        if self.tool_mass >= self.mass:
            raise RangeError(VehicleConfig, "tool_mass", f"expected less than the vehicle's mass ({self.mass:g} kg), "
                                                         f"got {self.tool_mass:g}")
        if self.sensor_offset >= self.pole_length:
            raise RangeError(VehicleConfig, "sensor_offset", f"expected less than pole_length ({self.pole_length:g} m: "
                                                             f"the sensor is at the pole root), got {self.sensor_offset:g}")


@dataclass(frozen=True)
class ControllerConfig:
    """Impedance controller: K = K_min + (K_max - K_min) diag(pi)."""

    k_l_range: tuple[float, float] = (20.0, 150.0)
    """Linear stiffness along the surface normal [N/m], learned (action 0)."""
    k_a_range: tuple[float, float] = (10.0, 24.0)
    """Angular stiffness about the pitch axis [N m/rad], learned (action 1). The upper end is
    past the delay bound on purpose: at 30 ms the free-flight pitch loop (I_yy 0.045, zeta 0.8)
    is stable to 18.8 (the PD loop through 30 ms plus the zero-order hold's half period;
    tests/test_physics.py) and limit-cycles at 24 (+-6.7 deg), but while sliding on a
    high-friction wall the contact friction damps it, and that is where a stiff pitch is needed. So the
    stiffest gain is only safe in contact at high friction: the trade the policy must learn
    (a constant k_a max chatters on low-friction patches). Lower bound well above the buckling
    stiffness l F_perp (<= 6 N m/rad)."""
    k_lin_fixed: tuple[float, float] = (150.0, 150.0)
    """Fixed linear stiffness along the lateral and sliding directions [N/m]."""
    k_ang_fixed: tuple[float, float] = (15.0, 15.0)
    """Fixed angular stiffness about roll and yaw [N m/rad]."""
    zeta: float = 0.8
    """Damping ratio. D = 2 zeta sqrt(K M) per axis (normalised by mass/inertia) so every axis
    has this damping ratio over the whole gain range."""
    gain_cutoff_hz: float = 2.0
    """First-order low-pass on the policy output (normalised gains) [Hz]."""
    gain_slew_per_s: float = 2.0
    """Slew-rate limit on the normalised gains [1/s] (full range in 0.5 s)."""

    ranges: ClassVar[dict[str, str]] = dict(k_l_range="(0, 100000]", k_a_range="(0, 100000]",
                                            k_lin_fixed="(0, 100000]", k_ang_fixed="(0, 100000]", zeta="(0, 10]",
                                            gain_cutoff_hz="(0, 1000]", gain_slew_per_s="(0, 1e12]")
    """Each numeric field's range (:func:`parse_range`), checked at construction."""

    def __post_init__(self):
        check_fields(self)
        ordered(self, "k_l_range", strict=True)
        ordered(self, "k_a_range", strict=True)


@dataclass(frozen=True)
class ActuatorConfig:
    """Simplified actuator: wrench saturation + fixed delay, applied to the body."""

    force_limit: float = 30.0
    """Per-axis limit on the feedback force [N]; the gravity feed-forward is added after
    clipping (limits centred on hover: +-30 N on the total could not carry 44 N of weight)."""
    torque_limit: float = 5.0
    """Per-axis limit on the feedback torque [N m]."""
    delay_s: float = 0.03
    """Actuation latency [s], an integer number of control periods (``model: delay``)."""
    model: str = "delay"
    """``delay``: the training sim's pure delay. ``lag``: the flight-like model — a first-order
    lag with time constant ``lag_s`` and rate limits, no pure delay."""
    lag_s: float = 0.03
    force_rate: float = 400.0
    """Rate limit of the applied force per axis [N/s] (``model: lag``)."""
    torque_rate: float = 60.0
    """Rate limit of the applied torque per axis [N m/s] (``model: lag``)."""

    ranges: ClassVar[dict[str, str]] = dict(force_limit="(0, 10000]", torque_limit="(0, 1000]", delay_s="[0, 1]",
                                            lag_s="(0, 1]", force_rate="(0, 1000000]", torque_rate="(0, 1000000]")
    """Each numeric field's range (:func:`parse_range`), checked at construction."""

    def __post_init__(self):
        check_fields(self)
        if self.model not in ("delay", "lag"):
            raise RangeError(ActuatorConfig, "model", f"expected 'delay' or 'lag', got {self.model!r}")


@dataclass(frozen=True)
class TaskConfig:
    """Timing and reference of one wall-sliding episode."""

    physics_dt: float = 0.0005
    """Physics time step [s]. 0.5 ms: with the compliant tip the contact numbers agree with
    those at 0.25 ms (at 1 ms the pitch-rate RMS of a k_a-max limit cycle on a low-friction
    wall was 35.6 vs 26.3 deg/s; ``research/probes/contact_convergence.py``)."""
    control_hz: int = 100
    duration_s: float = 15.0
    hover_s: float = 0.5
    """Hold the start pose in free flight before the approach."""
    approach_s: float = 2.0
    """Smooth (quintic) approach from free flight to the contact set point."""
    settle_s: float = 1.0
    """Hold in contact before sliding (the press happens in its first ``press_s``)."""
    press_s: float = 0.6
    """After the approach has brought the tip to the mapped surface at rest, the set point is
    pressed ``penetration`` into the wall over this time (quintic), so the tip lands softly
    rather than hitting the wall at the approach's speed (a compliant, lightly damped tip
    bounces off)."""
    slide_ramp_s: float = 0.5
    """Smooth ramp of the sliding speed from 0 to ``slide_speed``."""
    slide_speed: float = 0.2
    """Sliding speed upwards, parallel to gravity [m/s]."""
    penetration: float = 0.07
    """delta: reference tip point behind the (mapped) surface [m]."""
    start_gap: float = 0.15
    """Tip-to-surface gap at the start, in free flight [m]."""
    start_height: float = 1.0
    """Height of the ball centre at the start of contact (sliding coordinate origin) [m]."""
    init_position_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Initial position error of the body w.r.t. the reference [m] (world x, y, z)."""
    init_attitude_offset_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Initial roll, pitch, yaw error [deg]."""
    map_blend: float = 0.04
    """Length over which the mapped surface is blended across patch boundaries [m]."""
    ft_noise: tuple[float, float] = (0.0, 0.0)
    """Std of white noise on F/T force [N] and torque [N m] (off by default)."""
    imu_noise: tuple[float, float] = (0.0, 0.0)
    """Std of white noise on accelerometer [m/s^2] and gyro [rad/s]."""
    vibration_hz: float = 87.0
    """Rotor vibration frequency [Hz] (sampled at the control rate, so it aliases as on the
    vehicle's logs)."""
    ft_vibration: float = 0.0
    """Amplitude of the rotor vibration on each F/T force axis [N] (0: off)."""
    imu_vibration: float = 0.0
    """Amplitude of the rotor vibration on the accelerometer [m/s^2] (x, y at 0.3 of z)."""
    ft_bias_walk: float = 0.0
    """Random-walk drift of the F/T force bias [N/sqrt(s)] (0: off)."""

    ranges: ClassVar[dict[str, str]] = dict(
        physics_dt="(0, 0.01]", control_hz="[1, 10000]", duration_s="(0, 3600]", hover_s="[0, 3600]",
        approach_s="(0, 3600]", settle_s="[0, 3600]", press_s="(0, 3600]", slide_ramp_s="(0, 3600]",
        slide_speed="[0, 10]", penetration="[0, 1]", start_gap="[0, 10]", start_height="[0, 1000]",
        init_position_offset="[-10, 10]", init_attitude_offset_deg="[-180, 180]", map_blend="[0, 10]",
        ft_noise="[0, 1000]", imu_noise="[0, 1000]", vibration_hz="[0, 100000]", ft_vibration="[0, 1000]",
        imu_vibration="[0, 1000]", ft_bias_walk="[0, 1000]")
    """Each numeric field's range (:func:`parse_range`), checked at construction."""

    def __post_init__(self):
        check_fields(self)
        if self.physics_dt * self.control_hz > 1.0 + 1e-9:
            raise RangeError(TaskConfig, "physics_dt", f"expected at most one control period (1/control_hz = "
                                                       f"{1.0 / self.control_hz:g} s), got {self.physics_dt:g}")

    @property
    def n_substeps(self) -> int:
        return int(round(1.0 / (self.control_hz * self.physics_dt)))

    @property
    def control_dt(self) -> float:
        return 1.0 / self.control_hz

    @property
    def n_steps(self) -> int:
        return int(round(self.duration_s * self.control_hz))

    @property
    def contact_start_s(self) -> float:
        """When contact is commanded (the end of the approach)."""
        return self.hover_s + self.approach_s

    @property
    def slide_start_s(self) -> float:
        return self.hover_s + self.approach_s + self.settle_s

    @property
    def travel(self) -> float:
        """Distance the reference slides in one episode [m]."""
        slide = max(0.0, self.duration_s - self.slide_start_s)
        return self.slide_speed * max(0.0, slide - 0.5 * self.slide_ramp_s)


@dataclass(frozen=True)
class ContactConfig:
    """The tip's contact with the wall as a physical spring-damper.

    The real tool is a ping-pong ball on a pole: its compliance along the surface normal is a
    physical quantity (pole bending + ball shell, order 1e3 N/m, lightly damped). MuJoCo's
    contact is mapped onto it (``vicdata.sim.model.contact_solref``): direct stiffness/damping
    solref scaled by the contact's approximate inverse mass, and a small constant impedance, so
    that the constraint force is the penalty force ``max(0, k p + b dp/dt)`` of the penetration
    p to within ~``impedance``. The contact numbers (losses, force variation) then depend on
    these two physical values, not on a numerical time constant, and converge with the time step
    (``tests/test_contact.py``, ``research/probes/contact_convergence.py``)."""

    stiffness: float = 1000.0
    """Normal stiffness of pole + ball [N/m]; 1.4 N (k_l min * delta) compresses it 1.4 mm."""
    damping: float = 3.0
    """Normal damping [N s/m]: light (damping ratio ~0.02 against the vehicle's 4.5 kg)."""
    impedance: float = 0.01
    """MuJoCo constraint impedance d (solimp, constant). The contact force deviates from the
    penalty law by about this fraction of the applied force; much smaller makes the friction
    constraint softer than needed (see ``impratio``)."""
    impratio: float = 100.0
    """MuJoCo's frictional-to-normal impedance ratio (elliptic cones): keeps the friction
    constraint hard while the normal one is a soft spring, so |F_t| = mu F_n while sliding."""
    in_contact_gap: float = 0.001
    """The tip counts as in contact while its geometric gap to the surface is below this [m]:
    the privileged in-contact flag, the rollout table's ``in_contact`` and the evaluation's
    ``out_of_contact_s`` (a definition, not physics: the contact force follows the spring)."""

    ranges: ClassVar[dict[str, str]] = dict(stiffness="(0, 10000000]", damping="[0, 100000]", impedance="(0, 1)",
                                            impratio="(0, 1000000]", in_contact_gap="[0, 1]")
    """Each numeric field's range (:func:`parse_range`), checked at construction."""

    def __post_init__(self):
        check_fields(self)


@dataclass(frozen=True)
class RandomisationConfig:
    """Per-episode randomisation, drawn from the episode seed."""

    mass_rel: float = 0.05
    """Uniform relative mass error +-."""
    inertia_rel: float = 0.10
    """Uniform relative error per inertia axis +-."""
    com_offset: float = 0.005
    """Uniform CoM offset per axis +- [m]."""
    delay_s: tuple[float, float] = (0.02, 0.034)
    """Uniform actuation delay range [s], rounded to control periods (2 or 3 at 100 Hz). The
    pitch loop at k_a max (20 N m/rad) is stable at 30 ms and oscillates at 40 ms."""
    saturation_rel: float = 0.10
    """Uniform relative error of the force/torque limits +-."""
    map_error: float = 0.01
    """Std of the surface-map error along the normal [m]."""
    friction_rel: float = 0.0
    """Uniform relative error of every patch friction of the episode +- (one factor per
    episode). 0 in the default sim, so evaluation surfaces keep the frictions they state; the
    training recipes set it (a real wall's friction is known to tens of percent at best, and a
    student that saw only a handful of exact values interpolates poorly between them)."""
    contact_stiffness_rel: float = 0.3
    """Uniform relative error of the tip's contact stiffness +- (700-1300 N/m by default)."""
    contact_damping_rel: float = 0.3
    """Uniform relative error of the tip's contact damping +-."""
    enabled: bool = True

    ranges: ClassVar[dict[str, str]] = dict(mass_rel="[0, 1)", inertia_rel="[0, 1)", com_offset="[0, 1]",
                                            delay_s="[0, 1]", saturation_rel="[0, 1)", map_error="[0, 1]",
                                            friction_rel="[0, 1)", contact_stiffness_rel="[0, 1)",
                                            contact_damping_rel="[0, 1)")
    """Each numeric field's range (:func:`parse_range`), checked at construction. A relative spread
    r draws x (1 + r u), u in [-1, 1]: below 1, so a mass, friction or stiffness stays positive."""

    def __post_init__(self):
        check_fields(self)
        ordered(self, "delay_s")


@dataclass(frozen=True)
class TerminationConfig:
    """Instability / workspace limits that end an episode (``terminated``)."""

    max_tilt_deg: float = 45.0
    max_rate: float = 10.0
    """Angular rate limit [rad/s]."""
    max_position_error: float = 0.5
    """Distance from the reference [m]."""

    ranges: ClassVar[dict[str, str]] = dict(max_tilt_deg="(0, 180]", max_rate="(0, 10000]",
                                            max_position_error="(0, 1000]")
    """Each numeric field's range (:func:`parse_range`), checked at construction."""

    def __post_init__(self):
        check_fields(self)


@dataclass(frozen=True)
class RewardConfig:
    """Weights of r = -l_R|e_R|^2 - l_p|e_p|^2 - l_d d^2 - l_w|w|^2 - l_a|a/|a| - a_/|a_||^2
    - l_c (max(0, F_min - F)/F_min)^2.

    The terms are put on the same order of magnitude, measured with the compliant
    tip as the mean |term| per control period on the three training families
    (``research/probes/contact_convergence.py``): over the teacher and the nine grid constants the
    five state terms are within 10x of each other (attitude 0.27 ... position 0.028 on the
    validation walls of ``research/probes/teacher_validation.py``), and for the teacher all six are
    (attitude 0.046 ... rate and action 0.0048). The action term is exactly 0 for a constant (it
    never turns its gains), so it cannot be put on the order of the others over the constants
    (the first action has no predecessor: the term starts at the second). l_a
    200 and l_w 0.13 bring the teacher's smallest terms within 10x of its largest. With l_p 100,
    l_a 1, l_c 1 the action term is 1100x below the attitude term and the contact and position
    terms 12x and 10x below. l_d 250 000 puts the teacher's distance term at ~1/10 of its
    attitude term (at 200 000 it is 1/12: the teacher presses hard and hops little).
    Per step: 1 mm of gap costs as much as 6.4 deg of attitude error (l_d / l_R = 1.25e4), 1 cm of
    tangential tracking error as much as 1.6 deg, 1 rad/s of body rate as much as 4.6 deg, a
    period with the tool off the wall (F = 0) as much as 18 deg. With l_d 2000 and l_w 2,
    losing contact is free and the minimum normal stiffness wins on every family."""

    attitude: float = 20.0
    position: float = 150.0
    distance: float = 250_000.0
    rate: float = 0.13
    action: float = 200.0
    contact: float = 2.0
    """l_c: cost of one control period with the tool off the wall (contact force 0)."""
    contact_floor_n: float = 1.0
    """F_min [N]: contact forces below it are penalised, quadratically in the shortfall."""

    ranges: ClassVar[dict[str, str]] = dict(attitude="[0, 1e9]", position="[0, 1e9]", distance="[0, 1e9]",
                                            rate="[0, 1e9]", action="[0, 1e9]", contact="[0, 1e9]",
                                            contact_floor_n="(0, 1000]")
    """Each numeric field's range (:func:`parse_range`), checked at construction."""

    def __post_init__(self):
        check_fields(self)


@dataclass(frozen=True)
class SimConfig:
    vehicle: VehicleConfig = field(default_factory=VehicleConfig)
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    actuator: ActuatorConfig = field(default_factory=ActuatorConfig)
    contact: ContactConfig = field(default_factory=ContactConfig)
    task: TaskConfig = field(default_factory=TaskConfig)
    randomisation: RandomisationConfig = field(default_factory=RandomisationConfig)
    termination: TerminationConfig = field(default_factory=TerminationConfig)
    reward: RewardConfig = field(default_factory=RewardConfig)

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any] | None, source: str = "", path: str = "config") -> "SimConfig":
        """The config with the sections and fields of ``data`` changed, checked strictly; errors
        name ``source`` (the file) and the key below ``path``."""
        try:
            return documents.from_dict(cls, data or {}, source, path, ConfigError)
        except RangeError as exc:                 # a field outside its range: named where it was given
            raise relocate(exc, cls, source, path, ConfigError) from None

    def replace(self, **sections: Any) -> "SimConfig":
        """``cfg.replace(task=dict(duration_s=6))`` -> a copy with fields of sections changed."""
        out = {}
        for name, changes in sections.items():
            current = getattr(self, name)
            out[name] = dataclasses.replace(current, **changes) if isinstance(changes, dict) else changes
        return dataclasses.replace(self, **out)
