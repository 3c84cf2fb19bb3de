"""MJCF of the vehicle and of a wall built from a surface.

World frame: z up (gravity -z), the nominal wall surface is the plane x = 0 and
the vehicle flies at x < 0 with its body x axis (the pole) pointing at the wall.
The sliding coordinate s runs along +z from the start of contact,
z = start_height + s. Each patch is a box whose vehicle-side face is the patch's
plane; ``offset`` moves the face towards the vehicle (-x), ``tilt_deg`` rotates
it about the lateral (y) axis about the face centre so that consecutive tilted
faces of a continuous profile meet at their edges.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np

from vicdata.config import SimConfig
from vicdata.surfaces import Surface

WALL_THICKNESS = 0.05
WALL_HALF_WIDTH = 0.4
LEAD_IN = 0.6
"""The first patch extends this far below the start of contact, the last one beyond its end [m]."""
# sensor layout in sensordata (all read in the site frames); ``tip_touch`` is the true normal
# force of the tip-wall contact (MuJoCo touch sensor on a site around the ball): simulator truth
SENSORS = (("ft_force", 3), ("ft_torque", 3), ("imu_accel", 3), ("imu_gyro", 3), ("tip_touch", 1))


def sensor_slices() -> dict[str, slice]:
    out, i = {}, 0
    for name, dim in SENSORS:
        out[name] = slice(i, i + dim)
        i += dim
    return out


def patch_boxes(surface: Surface, start_height: float) -> list[dict]:
    """Geometry of the wall boxes: centre, half sizes, rotation about y, friction."""
    a = surface.arrays()
    n = len(surface.patches)
    boxes = []
    for i in range(n):
        s0, s1 = a["start"][i], a["end"][i]
        if i == 0:
            s0 -= LEAD_IN
        if i == n - 1:
            s1 += LEAD_IN
        tilt = float(a["tilt"][i])
        mid_s = 0.5 * (a["start"][i] + a["end"][i])  # the tilt pivot is the patch's own centre
        face_mid_s = 0.5 * (s0 + s1)
        face_off = a["offset"][i] + math.tan(tilt) * (face_mid_s - mid_s)
        half_len = 0.5 * (s1 - s0) / math.cos(tilt)
        # face centre in world (x, z); inward normal (into the wall) n = (cos t, sin t) in (x, z);
        # the box is rotated by -tilt about y so that its face comes towards the vehicle going up
        fx, fz = -face_off, start_height + face_mid_s
        nx, nz = math.cos(tilt), math.sin(tilt)
        cx, cz = fx + nx * WALL_THICKNESS / 2, fz + nz * WALL_THICKNESS / 2
        boxes.append({"centre": (cx, 0.0, cz), "half": (WALL_THICKNESS / 2, WALL_HALF_WIDTH, half_len),
                      "tilt": tilt, "friction": float(a["friction"][i])})
    return boxes


MAX_PATCHES = 48
"""The most patches a surface may have."""
NEAR_PATCHES = 3
"""Patch bodies in a compiled model. Before every control period :class:`PatchSlots` puts the
wall's patch under the tip and its two neighbours into them (patch k in body k mod 3); the tip,
a 2 cm ball moving at most a few millimetres per period, cannot reach any other patch (the
shortest patch of any suite is 8 cm). Each body costs a physics step as much as its box: with
one body per patch the step's cost grows with the patch count (``benchmarks/sim_throughput.py``). ``NEAR_PATCHES =
MAX_PATCHES`` builds the whole wall, every patch in its own body (the reference the near-tip
model is tested against)."""
_PARK = (50.0, 0.0, -50.0)
_PARK_STRIDE = 3.0
"""Unused patch bodies are parked far from the vehicle and from each other (distinct places, so
their bounding boxes never overlap: overlapping ones cost the broad phase a pair each)."""


def _park(slot: int) -> tuple[float, float, float]:
    return (_PARK[0] + _PARK_STRIDE * slot, _PARK[1], _PARK[2])


def _fmt(v) -> str:
    return " ".join(f"{float(x):.9g}" for x in np.atleast_1d(v))


def tool_geometry(cfg: SimConfig) -> dict[str, np.ndarray]:
    """Mass properties of body vs tool such that the total equals the configured vehicle."""
    veh = cfg.vehicle
    m_tool = veh.tool_mass
    m_body = veh.mass - m_tool
    tool_pos = np.array([veh.pole_length, 0.0, 0.0])     # tool mass lumped at the ball centre
    ipos = -m_tool * tool_pos / m_body                    # keeps the total CoM at the body origin
    d_body = tool_pos - ipos
    par = m_tool * (np.dot(d_body, d_body) * np.eye(3) - np.outer(d_body, d_body))
    par_body = m_body * (np.dot(ipos, ipos) * np.eye(3) - np.outer(ipos, ipos))
    inertia = np.array(veh.inertia) - np.diag(par) - np.diag(par_body)
    if np.any(inertia <= 0):
        raise ValueError(f"vehicle.inertia {veh.inertia} too small for the tool mass")
    return {"m_body": m_body, "ipos": ipos, "inertia": inertia, "par": np.diag(par) + np.diag(par_body)}


def build_mjcf(cfg: SimConfig) -> str:
    """The model with ``NEAR_PATCHES`` parked patch bodies; see :class:`PatchSlots`."""
    veh, task = cfg.vehicle, cfg.task
    l, r, s_off = veh.pole_length, veh.tip_radius, veh.sensor_offset
    tg = tool_geometry(cfg)
    # one static body per patch: moving the *body* keeps its geom's bounding volume valid; the
    # patches have priority, so their contact parameters govern the tip-wall contact
    # (their solref, the tip's physical stiffness and damping, is set by apply_contact)
    solver = 'solimp="{0} {0} 0.001 0.5 2"'.format(f"{cfg.contact.impedance:.9g}")
    geoms = "\n".join(
        f'    <body name="patch{i}" pos="{_fmt(_park(i))}"><geom name="patch{i}" type="box" '
        f'size="0.025 0.4 0.5" friction="0.5 0.005 0.0001" priority="1" condim="3" {solver} '
        f'contype="1" conaffinity="1"/></body>'
        for i in range(NEAR_PATCHES))
    gear = "\n".join(
        f'    <motor name="w{i}" joint="root" gear="{_fmt(np.eye(6)[i])}"/>' for i in range(6))
    return f"""<mujoco model="wallslide">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="{task.physics_dt:.9g}" gravity="0 0 -9.81" cone="elliptic" impratio="{cfg.contact.impratio:.9g}"/>
  <default><geom contype="0" conaffinity="0"/></default>
  <visual><global offwidth="640" offheight="480"/></visual>
  <worldbody>
    <light pos="-1 -1 3" dir="0.3 0.3 -1"/>
{geoms}
    <body name="vehicle" pos="{-(l + r + task.start_gap):.9g} 0 {task.start_height:.9g}">
      <freejoint name="root"/>
      <inertial pos="{_fmt(tg['ipos'])}" mass="{tg['m_body']:.9g}" diaginertia="{_fmt(tg['inertia'])}"/>
      <geom name="hull" type="box" size="0.12 0.2 0.04" rgba="0.2 0.3 0.8 1"/>
      <site name="imu" pos="0 0 0"/>
      <body name="pole" pos="{s_off:.9g} 0 0">
        <inertial pos="{l - s_off:.9g} 0 0" mass="{veh.tool_mass:.9g}" diaginertia="1e-7 1e-7 1e-7"/>
        <site name="ft" pos="0 0 0"/>
        <geom name="pole" type="capsule" fromto="0 0 0 {l - s_off - r:.9g} 0 0" size="0.008" rgba="0.1 0.1 0.1 1"/>
        <geom name="tip" type="sphere" pos="{l - s_off:.9g} 0 0" size="{r:.9g}" contype="1" conaffinity="1"
              friction="0 0 0" rgba="1 0.6 0.1 1"/>
        <site name="tip_touch" type="sphere" pos="{l - s_off:.9g} 0 0" size="{1.5 * r:.9g}" rgba="0 0 0 0"/>
      </body>
    </body>
  </worldbody>
  <actuator>
{gear}
  </actuator>
  <sensor>
    <force name="ft_force" site="ft"/>
    <torque name="ft_torque" site="ft"/>
    <accelerometer name="imu_accel" site="imu"/>
    <gyro name="imu_gyro" site="imu"/>
    <touch name="tip_touch" site="tip_touch"/>
  </sensor>
</mujoco>
"""


def compile_model(cfg: SimConfig) -> mujoco.MjModel:
    """The compiled model with the nominal contact (episodes set their own: apply_contact)."""
    model = mujoco.MjModel.from_xml_string(build_mjcf(cfg))
    apply_contact(model, cfg.contact.stiffness, cfg.contact.damping)
    return model


def patch_slots(model: mujoco.MjModel) -> int:
    """The number of patch bodies of a compiled model."""
    n = 0
    while mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, f"patch{n}") >= 0:
        n += 1
    return n


def check_patches(surface: Surface) -> None:
    if len(surface.patches) > MAX_PATCHES:
        raise ValueError(f"surface {surface.name!r}: {len(surface.patches)} patches, at most {MAX_PATCHES} "
                         "are supported; use longer patches")


def _set_slot(model: mujoco.MjModel, slot: int, centre, half, tilt: float, friction: float) -> None:
    gid, bid = model.geom(f"patch{slot}").id, model.body(f"patch{slot}").id
    model.body_pos[bid] = centre
    t = -tilt
    model.body_quat[bid] = (math.cos(t / 2), 0.0, math.sin(t / 2), 0.0)
    model.geom_size[gid] = half
    model.geom_friction[gid] = (friction, 0.005, 0.0001)
    shade = min(friction, 1.0)
    model.geom_rgba[gid] = (0.35 + 0.6 * shade, 0.55 - 0.3 * shade, 0.35, 1.0)
    model.geom_aabb[gid] = np.concatenate([np.zeros(3), half])
    model.geom_rbound[gid] = float(np.linalg.norm(half))
    model.bvh_aabb[model.body_bvhadr[bid]] = np.concatenate([np.zeros(3), half])


def _park_slot(model: mujoco.MjModel, slot: int) -> None:
    _set_slot(model, slot, _park(slot), np.array([0.025, 0.4, 0.5]), 0.0, 0.5)
    model.geom_rgba[model.geom(f"patch{slot}").id] = (0, 0, 0, 0)


_UNPLACED = np.iinfo(np.intp).min


class PatchSlots:
    """Which wall patch sits in each patch body of B models, moved along with the tip.

    ``update(models, walls, s)`` before every control period (``s`` (B,): the tip's path
    coordinate) puts patch k of row b's wall into body ``k % n`` of model b for every k within
    one patch of the one under the tip (all patches when the model has a body for each) and
    parks the bodies left over. Only bodies whose patch changed are written, so a period
    without a patch crossing costs one vectorised comparison."""

    def __init__(self, n_slots: int, batch: int):
        self.n = n_slots
        self.assigned = np.full((batch, n_slots), -2, dtype=np.intp)   # -2: not set, -1: parked
        self.centre = np.full(batch, _UNPLACED, dtype=np.intp)         # patch under the tip when placed

    def forget(self, rows) -> None:
        """Rows that start a new episode (their models get placed afresh)."""
        self.assigned[rows] = -2
        self.centre[rows] = _UNPLACED

    def take_rows(self, rows, other: "PatchSlots") -> None:
        """Rows ``rows`` are now ``other``'s (restarted episodes placed by ``other``)."""
        self.assigned[rows] = other.assigned
        self.centre[rows] = other.centre

    def wanted(self, walls, centre: np.ndarray) -> np.ndarray:
        """(B, n) the patch each body should hold with patch ``centre`` (B,) under the tip."""
        b, count = len(centre), walls.count
        if self.n >= walls.friction.shape[1]:
            k = np.broadcast_to(np.arange(self.n), (b, self.n))
            return np.where(k < count[:, None], k, -1)
        span = (self.n - 1) // 2
        k = centre[:, None] + np.arange(-span, self.n - span)          # n consecutive: distinct mod n
        want = np.full((b, self.n), -1, dtype=np.intp)
        r, c = np.nonzero((k >= 0) & (k < count[:, None]))
        want[r, k[r, c] % self.n] = k[r, c]
        return want

    def update(self, models: list, walls, s: np.ndarray) -> None:
        centre = walls.patch.nearest(np.asarray(s, dtype=np.float64))
        if np.array_equal(centre, self.centre):
            return                                   # no row crossed a patch: nothing moves
        self.place(models, walls, centre)

    def place(self, models: list, walls, centre: np.ndarray) -> None:
        """Put patch ``centre`` (B,) of each row's wall, and its neighbours, into the models' bodies
        (what :meth:`update` does when the tip reaches it; a restored environment's placement)."""
        centre = np.asarray(centre, dtype=np.intp)
        want = self.wanted(walls, centre)
        for b, j in zip(*np.nonzero(want != self.assigned)):
            k = want[b, j]
            if k < 0:
                _park_slot(models[b], j)
            else:
                _set_slot(models[b], j, walls.box_centre[b, k], walls.box_half[b, k], float(walls.tilt[b, k]),
                          float(walls.friction[b, k]))
        self.assigned, self.centre = want, centre


def apply_vehicle(model: mujoco.MjModel, cfg: SimConfig, mass: float, inertia: np.ndarray,
                  com_offset: np.ndarray) -> None:
    """Set the vehicle's true mass properties (per-episode randomisation) in ``model``."""
    tg = tool_geometry(cfg)
    bid = model.body("vehicle").id
    scale = inertia / np.array(cfg.vehicle.inertia)
    model.body_mass[bid] = mass - cfg.vehicle.tool_mass
    model.body_inertia[bid] = tg["inertia"] * scale
    model.body_ipos[bid] = tg["ipos"] + com_offset


def contact_solref(model: mujoco.MjModel, stiffness: float, damping: float) -> tuple[float, float]:
    """MuJoCo solref for a tip-wall contact of physical ``stiffness`` [N/m] and ``damping`` [N s/m].

    With a constant impedance d (solimp d0 = dmax = d) and direct solref (-s0, -s1), MuJoCo's
    contact force on penetration p is f = d/(A + R) (s0/d p + s1/d dp/dt - a0), where
    R = (1 - d)/d A' is the regulariser built from the approximate inverse mass A' of the
    contact (the two bodies' ``body_invweight0``). For small d, A + R -> A'/d and
    f -> (s0 p + s1 dp/dt) / ((1 - d) A') (the d·a0 term is ~d of the applied force): a penalty
    spring-damper, clamped at 0 by the solver. So s0 = k (1 - d) A', s1 = b (1 - d) A'
    (measured: static force / penetration = k to 0.1 %, tests/test_contact.py)."""
    body = model.geom_bodyid[model.geom("tip").id]
    d = float(model.geom_solimp[model.geom("patch0").id, 0])
    inv_mass = float(model.body_invweight0[body, 0]) * (1.0 - d)   # the static wall adds nothing
    return stiffness * inv_mass, damping * inv_mass


def apply_contact(model: mujoco.MjModel, stiffness: float, damping: float) -> None:
    """Set the tip's physical contact stiffness [N/m] and damping [N s/m] (per episode)."""
    s0, s1 = contact_solref(model, stiffness, damping)
    for i in range(patch_slots(model)):
        model.geom_solref[model.geom(f"patch{i}").id] = (-s0, -s1)
