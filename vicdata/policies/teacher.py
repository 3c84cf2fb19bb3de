"""The handcrafted privileged teacher."""
from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

from vicdata.config import ContactConfig, ControllerConfig, TaskConfig
from vicdata.errors import VicdataError


def _ramp(x, lo, hi):
    return np.minimum(np.maximum((x - lo) / (hi - lo), 0.0), 1.0)


@dataclass(frozen=True)
class HandcraftedTeacher:
    """Gains from the privileged friction, contact state and surface ahead of the tip.

    Rule (normalised gains, 0 = K_min, 1 = K_max), applied in this order. The study's task
    has three criteria (track, keep the contact force positive, stay stable): the rule meets
    the second first and spends what is left on the lowest tilt.

    * friction schedule (in contact): piecewise linear in mu, the true friction at the contact
      point, through ``k_l_knots`` and ``k_a_flat_knots`` (flat ground ahead) or ``k_a_knots``
      (uneven ground ahead) at ``mu_knots`` (constant outside). The normal stiffness is as low
      as the contact floor allows (less normal force, less friction torque l mu F_perp); the
      pitch stiffness rises with friction as far as stability allows (the stiffest pitch gain
      is beyond the free-flight delay bound, only the friction of a high-mu contact damps it).
    * contact floor: ``k_l`` never drops below the stiffness whose steady normal force is
      ``hold_force_n`` on flat ground ahead (one value, or one per friction knot),
      ``hold_force_onset_n`` on flat ground around the start of the slide (the breakaway from
      static friction), ``hold_force_rough_n`` where the ground within the look-ahead is uneven
      (height range > ``flat_tol``; one value, or one per friction knot) and ``hold_force_step_n`` while a step is passed and for
      ``step_hold_s`` after it (F = k_l delta in series with the tip's compliance).
    * uneven surface: ``k_l`` is raised by ``k_l_rough * clip(r / rough_scale, 0, 1)``, r the
      height range of the surface within the look-ahead.
    * free flight (tip gap > ``contact_gap``: the approach, or a real loss of contact):
      ``k_a = k_a_free`` (inside the delay bound) and ``k_l = k_l_free``. Sub-centimetre hops
      keep the contact gains: switching to free-flight gains for them only added gain changes.
    * receding surface: if the surface within the first ``recede_points`` look-ahead points (0, 2,
      5 cm ahead by default) falls away by more than ``recede`` the tip would lose contact;
      ``k_l`` is raised to at least ``k_l_recede`` to follow it.
    * steps: where the surface rises by more than ``step_rise`` between two neighbouring
      look-ahead points (a discontinuity; a rock-like slope of 5 deg rises 4.4 mm over the
      widest 5 cm gap), ``k_l`` drops to the step floor (compliant, still pressing) and
      ``k_a`` goes to ``k_a_step`` until the step is passed.
    * slew: each output moves by at most ``slew`` per control period towards the rule's value
      (the teacher's only state), so a switch of mode is spread over a few periods instead of
      one jump: the gains reach the controller through its 2 Hz filter anyway, and the reward's
      action term (and a student imitating the labels) sees a smooth command.

    Tuned on validation walls only (``research/probes/teacher_validation.py``: fresh procedural walls
    drawn with the training families' frictions and step heights, terrain seeds 300-307, episode
    seeds 7000+; no held-out wall, friction or step height), with the reward (``RewardConfig``),
    against the nine constants, for contact first, then tilt, then return, and so that no constant
    dominates it in (position RMSE, attitude RMSE, contact lost). Measured there (8 walls per
    family, ``research/README.md``, flat / step / rock), each choice against its alternative:

    * flat floor 2 N instead of 3 N: high-friction tilt 2.1 -> 1.7 deg at 0.016 s of
      lost contact (1 N: 0.10-0.15 s, the k_a-vs-k_l limit cycle); step floor 2 N and k_a_step
      1.0 instead of 3 N and 0.4: contact lost on stepped walls 0.22 -> 0.10 s; steps as a
      neighbouring-point rise: the step mode does not fire on rock slopes; ``contact_gap`` 1 cm
      instead of 2 mm, and the slew: action term (at l_a 150) -25 / -46 / -113 -> -4 / -4 / -10.
    * a 2 N flat floor everywhere is dominated on flat walls by constant low k_l / mid
      k_a (attitude RMSE 1.54 vs 1.39 deg, contact lost 0.016 vs 0.094 s, that difference not
      significant): it pays for 2 N everywhere. The flat floor per friction knot (2.0, 2.0,
      1.6 N) with ``k_a_flat_knots`` (0.5, 0.8, 1.0): flat tilt 1.69 -> 1.47 deg (const low/mid
      1.48), attitude RMSE 1.41, contact lost 0.032 s, dominated by none; step 0.104 -> 0.114 s
      (1.8 N everywhere: 0.156 s; 1.4 N: 0.098 s lost on flat). The recede rule k_l 0.8 at 3 mm
      within 5 cm instead of k_l 0.5 at a 5.3 mm fall within 10 cm, and the rough floor 2.7 N
      instead of 3 N: rock contact lost 0.279 -> 0.215 s (const mid/mid 0.184 s) at 4.59 -> 4.62 deg
      high-friction tilt (0.57x mid/mid) and a higher return (-413 -> -377; the recede rule
      alone: 0.175 s but 0.61x).
    * on the held-out flat walls the constant low k_l / mid k_a (1.4 N) holds contact
      and dominates a 2 N teacher (position RMSE). On val-flat a 1.4 N hold loses contact only
      at the breakaway from static friction (the first 1.1 s of the slide, patches of mu >= 0.55),
      and on val-step within 0.5 s after a step, as the vehicle rebounds. So the flat floor is
      1.55 N at every friction, lifted to ``hold_force_onset_n`` 2 N from 1 s before to 1.5 s
      after the slide starts and to the step floor for ``step_hold_s`` 0.5 s after a step. Against
      the floor per friction knot, flat / step / rock: contact lost 0.032 / 0.114 / 0.215 ->
      0.016 / 0.108 / 0.194 s, high-friction
      tilt 0.24 / 0.20 / 0.57 -> 0.21 / 0.17 / 0.57x mid/mid, return -48.6 / -87.9 / -394.0 ->
      -45.5 / -71.1 / -387.8; attitude RMSE on val-flat 0.11 deg below low/mid's (paired,
      significant), position RMSE tied with it. (1.4 N instead of 1.55: tilt 0.19x, return
      -51.2 / -91.3, the reward's 1 N force floor is crossed more often.)

    * a rough floor per friction knot, 5.5 / 2.7 / 2.7 N (or 4 / 2.7 / 2.7) — more
      force on slippery rock, where it costs little tilt — leaves rock contact and high-friction
      tilt where they were (0.120 / 0.114 s against 0.116; 0.61x) and lowers the return (-398 /
      -381 against -360; 16 walls per family; flat walls and up steps unchanged, down steps 0.122
      / 0.115 s against 0.121), and students trained on its labels lose no less contact on rock
      (0.22-0.37 s, four models): not adopted. Without the recede rule (``recede`` out of reach)
      the same rule loses 0.55 s on rock (``research/probes/reactive_frontier.py``): seeing the ground
      fall away ahead is what keeps it on.

    The rough term was chosen on the training suites (``research/probes/teacher_search.py``);
    ``step_rise`` is 8 mm. A feedback term on the true contact force (raise k_l when it drops)
    changes nothing measurable: the 2 Hz gain filter is slower than a stick-slip hop.
    """

    mu_knots: tuple[float, float, float] = (0.1, 0.4, 0.7)
    k_l_knots: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Normal stiffness at the friction knots (the contact floor lifts it where lower)."""
    k_a_knots: tuple[float, float, float] = (0.5, 0.7, 1.0)
    """Pitch stiffness at the friction knots where the ground ahead is uneven."""
    k_a_flat_knots: tuple[float, float, float] = (0.5, 0.8, 1.0)
    """Pitch stiffness at the friction knots on flat ground ahead (where the floor is lowest)."""
    hold_force_n: float | tuple[float, float, float] = 1.55
    """Steady normal force [N] that the contact floor guarantees on flat ground ahead (one value,
    or one per friction knot, piecewise linear in mu between them)."""
    hold_force_rough_n: float | tuple[float, float, float] = 2.7
    """Steady normal force [N] of the floor where the ground ahead is uneven (one value, or one
    per friction knot, piecewise linear in mu between them)."""
    hold_force_step_n: float = 2.0
    """Steady normal force [N] of the floor while a step ahead is passed."""
    hold_force_onset_n: float = 2.0
    """Steady normal force [N] of the floor on flat ground around the start of the slide (the
    breakaway from static friction), inside ``onset_window_s`` (0: no onset floor)."""
    onset_window_s: tuple[float, float] = (-1.0, 1.5)
    """Window [s] around ``slide_start_s`` in which ``hold_force_onset_n`` applies (begins early
    enough for the 2 Hz gain filter to have lifted the force at the breakaway)."""
    slide_start_s: float = TaskConfig().slide_start_s
    """When the reference starts to slide [s] (the config's default)."""
    flat_tol: float = 0.0005
    """Height range [m] of the surface ahead below which the ground counts as flat."""
    k_l_range: tuple[float, float] = ControllerConfig.k_l_range
    """The controller's k_l range [N/m], to turn forces into gains (the config's default)."""
    penetration: float = TaskConfig.penetration
    """delta [m] (the config's default)."""
    contact_stiffness: float = ContactConfig.stiffness
    """Nominal tip contact stiffness [N/m] (the config's default)."""
    k_l_rough: float = 0.11
    rough_scale: float = 0.0047
    """Height range [m] of the surface ahead at which ``k_l_rough`` is fully added."""
    k_l_free: float = 0.24
    k_a_free: float = 0.37
    contact_gap: float = 0.01
    """Gap [m] above which the tip counts as off the wall for this rule."""
    k_l_recede: float = 0.8
    recede: float = 0.003
    """Fall-away [m] of the surface within the first ``recede_points`` look-ahead points that
    triggers ``k_l_recede``."""
    recede_points: int = 3
    """Look-ahead points (from the tip: 0, 2, 5, 10 cm) over which the fall-away is taken."""
    step_rise: float = 0.008
    """Rise [m] between neighbouring look-ahead points that counts as a step."""
    k_a_step: float = 1.0
    step_hold_s: float = 0.5
    """How long [s] after a step has left the look-ahead ``k_l`` keeps at least the step floor
    (the vehicle still rebounds from the step; 0: off)."""
    slew: float = 0.02
    """Largest change of each normalised gain per control period (0: none)."""
    name: str = "teacher"
    _state: dict = field(default_factory=dict, init=False, compare=False, repr=False)
    _cache: dict = field(default_factory=dict, init=False, compare=False, repr=False)

    @classmethod
    def reactive(cls) -> "HandcraftedTeacher":
        """The teacher with every rule that reads the ground ahead switched off (``teacher:reactive``):
        the ground always counts as flat (no rough floor, no rough k_l, the flat pitch knots), no
        recede rule, no step rule and so no step hold. It still reads the true friction at the
        contact point and the tip gap: a reference for what a policy without preview can do, not
        a deployable one."""
        return cls(flat_tol=float("inf"), k_l_rough=0.0, recede=float("inf"), step_rise=float("inf"),
                   name="teacher:reactive")

    @classmethod
    def from_spec(cls, spec: str) -> "HandcraftedTeacher":
        """The teacher with some parameters changed, written ``key=value/key=v1,v2,v3``
        (``teacher:k_a_step=0.3/hold_force_step_n=2.5`` on the command line): each key a field of
        this rule, each value of that field's kind (a number, ``True``/``False``, or as many
        comma-separated numbers as the default has). Its name is ``teacher:SPEC``."""
        defaults = {f.name: getattr(cls(), f.name) for f in fields(cls) if not f.name.startswith("_") and f.name != "name"}
        out = {}
        for item in str(spec).split("/"):
            key, eq, value = item.partition("=")
            key = key.strip()
            if not eq or key not in defaults:
                raise VicdataError(f"teacher:{spec}: {item!r} is not KEY=VALUE with KEY one of {', '.join(defaults)} "
                                   "(or teacher:reactive)")
            if key in out:
                raise VicdataError(f"teacher:{spec}: {key} given twice")
            out[key] = _parse_value(spec, key, value.strip(), defaults[key])
        return cls(**out, name=f"teacher:{spec}")

    def params(self) -> dict:
        """The rule's parameters (what a dataset's provenance records)."""
        return {f.name: getattr(self, f.name) for f in fields(self) if not f.name.startswith("_")}

    def contact_floor(self, force_n=None):
        """The normalised k_l whose steady normal force on a flat wall is ``force_n`` (default
        ``hold_force_n``; an array gives an array): k delta k_c / (k + k_c) = F  ->
        k = F k_c / (delta k_c - F)."""
        f = np.asarray(self.hold_force_n if force_n is None else force_n, dtype=float)
        kc = self.contact_stiffness
        k = f * kc / (self.penetration * kc - f)
        lo, hi = self.k_l_range
        out = np.minimum(np.maximum((k - lo) / (hi - lo), 0.0), 1.0)
        return float(out) if out.ndim == 0 else out

    def _tables(self) -> dict:
        """The rule's constants as arrays, built once: the five friction schedules (k_l, k_a on
        uneven and on flat ground, flat and rough hold force) as base + d1 s1 + d2 s2."""
        tab = self._cache
        if not tab:
            knots = np.array([np.broadcast_to(np.asarray(v, dtype=float), (3,)) for v in
                              (self.k_l_knots, self.k_a_knots, self.k_a_flat_knots, self.hold_force_n,
                               self.hold_force_rough_n)])
            tab.update(base=knots[:, 0], d1=knots[:, 1] - knots[:, 0], d2=knots[:, 2] - knots[:, 1],
                       step_floor=self.contact_floor(self.hold_force_step_n))
        return tab

    def act(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        """The rule's gains, each moved towards its target by at most ``slew`` per control
        period. The teacher's state: its last output and, per episode, until when a passed step
        still holds the step floor (``step_hold_s``); restarted when the episode time goes back
        or the batch changes size, i.e. at every new episode; the same period asked twice gets
        the same answer."""
        clock = np.asarray(observation["time"]).reshape(-1)
        t, n = float(clock[0]), len(clock)
        st = self._state
        fresh = "time" not in st or t < st["time"] or st.get("n") != n
        if not fresh and t == st["time"]:
            return st["last"].copy()                # asked twice for the same period
        if fresh:
            st.clear()
        until = st.get("step_until", np.full(n, -np.inf))
        step = self.step_ahead(observation)
        target = self.rule(observation, after_step=t < until, step=step)
        st["step_until"] = np.where(step, t + self.step_hold_s, until)
        if self.slew > 0.0 and not fresh:
            last = st["last"]
            out = last + np.minimum(np.maximum(target - last, -self.slew), self.slew)
        else:
            out = target
        st.update(last=out.copy(), time=t, n=n)
        return out

    def step_ahead(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        """(B,) bool: a step (a rise above ``step_rise`` between neighbouring look-ahead points)."""
        h = np.asarray(observation["privileged_heights"])
        return (h[:, 1:] - h[:, :-1]).max(axis=1) > self.step_rise

    def rule(self, observation: dict[str, np.ndarray], after_step: np.ndarray | None = None,
             step: np.ndarray | None = None) -> np.ndarray:
        """The gains the rule asks for at this observation; ``after_step`` (B,) bool marks the
        episodes within ``step_hold_s`` of a step (the only history the rule reads); ``step``
        (B,) bool: :meth:`step_ahead`, if already known."""
        tab = self._tables()
        mu = np.asarray(observation["privileged_friction"])[:, 0]
        m = self.mu_knots
        s1, s2 = _ramp(mu, m[0], m[1])[:, None], _ramp(mu, m[1], m[2])[:, None]
        # (B, 5): k_l, k_a (uneven ahead), k_a (flat ahead), flat and rough hold force
        sched = tab["base"] + tab["d1"] * s1 + tab["d2"] * s2
        heights = np.asarray(observation["privileged_heights"])
        span = heights.max(axis=1) - heights.min(axis=1)
        uneven = span > self.flat_tol
        k_a = np.where(uneven, sched[:, 1], sched[:, 2])
        flat_force = sched[:, 3]
        if self.hold_force_onset_n > 0.0:
            t = np.asarray(observation["time"], dtype=float).reshape(-1) - self.slide_start_s
            onset = (t >= self.onset_window_s[0]) & (t < self.onset_window_s[1])
            flat_force = np.where(onset, np.maximum(flat_force, self.hold_force_onset_n), flat_force)
        floor = self.contact_floor(np.where(uneven, sched[:, 4], flat_force))
        k_l = np.maximum(sched[:, 0], floor)
        k_l = np.minimum(k_l + self.k_l_rough * _ramp(span, 0.0, self.rough_scale), 1.0)
        free = np.asarray(observation["privileged_gap"])[:, 0] > self.contact_gap
        k_l = np.where(free, self.k_l_free, k_l)
        k_a = np.where(free, self.k_a_free, k_a)
        recede = heights[:, :self.recede_points].min(axis=1) < -self.recede
        k_l = np.where(recede, np.maximum(k_l, self.k_l_recede), k_l)
        if after_step is not None:
            held = np.asarray(after_step, dtype=bool) & ~free
            k_l = np.where(held, np.maximum(k_l, tab["step_floor"]), k_l)
        if step is None:
            step = self.step_ahead(observation)
        k_l = np.where(step, tab["step_floor"], k_l)
        k_a = np.where(step, self.k_a_step, k_a)
        return np.stack([k_l, k_a], -1)


def _parse_value(spec: str, key: str, value: str, default):
    """``value`` as the kind of ``default`` (bool, int, float, or a tuple of as many floats)."""
    where = f"teacher:{spec}: {key}={value}"
    if isinstance(default, bool):
        if value not in ("True", "False"):
            raise VicdataError(f"{where}: expected True or False")
        return value == "True"
    try:
        numbers = [float(v) for v in value.split(",")]
    except ValueError:
        raise VicdataError(f"{where}: expected a number" + (f" or {len(default)} comma-separated numbers"
                                                           if isinstance(default, (tuple, list)) else "")) from None
    if not all(np.isfinite(numbers)):
        raise VicdataError(f"{where}: expected finite numbers")
    if isinstance(default, (tuple, list)):
        if len(numbers) != len(default):
            raise VicdataError(f"{where}: expected {len(default)} comma-separated numbers, got {len(numbers)}")
        return tuple(numbers)
    if len(numbers) != 1:
        raise VicdataError(f"{where}: expected one number")
    if isinstance(default, int):
        if numbers[0] != int(numbers[0]):
            raise VicdataError(f"{where}: expected a whole number")
        return int(numbers[0])
    return numbers[0]
