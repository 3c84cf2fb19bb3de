"""The user's surface spec (DESIGN §7): patches along the sliding path, or procedural terrain.

A surface is a list of patches concatenated along the sliding direction from
the start of contact. Each patch is a planar face with its own Coulomb
friction, an offset along the normal (``offset > 0`` moves it towards the
vehicle: a step up) and a tilt about the lateral axis (``tilt_deg > 0``: the
face comes towards the vehicle as one slides up). Procedural kinds expand into
patches deterministically from their seed.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from vicdata.errors import VicdataError


class SurfaceError(VicdataError):
    """An invalid surface spec; the message names the document, key and value."""


@dataclass(frozen=True)
class Patch:
    length: float
    friction: float
    offset: float = 0.0
    tilt_deg: float = 0.0


@dataclass(frozen=True)
class Surface:
    name: str
    patches: tuple[Patch, ...]
    spec: dict | None = None
    """The document this surface came from (kept for provenance)."""

    @property
    def length(self) -> float:
        return float(sum(p.length for p in self.patches))

    def arrays(self) -> dict[str, np.ndarray]:
        """Patch table as arrays: start/end along the path, friction, offset, tilt [rad]."""
        lengths = np.array([p.length for p in self.patches])
        end = np.cumsum(lengths)
        return {
            "start": end - lengths,
            "end": end,
            "friction": np.array([p.friction for p in self.patches]),
            "offset": np.array([p.offset for p in self.patches]),
            "tilt": np.deg2rad([p.tilt_deg for p in self.patches]),
        }

    def with_friction_scale(self, factor: float) -> "Surface":
        """The same wall with every patch friction multiplied by ``factor`` (itself if 1)."""
        if factor == 1.0:
            return self
        return dataclasses.replace(self, patches=tuple(dataclasses.replace(p, friction=p.friction * float(factor))
                                                        for p in self.patches))

    def patch_index(self, s: np.ndarray) -> np.ndarray:
        """Index of the patch under path coordinate ``s`` (clamped to the wall)."""
        a = self.arrays()
        return np.clip(np.searchsorted(a["end"], s, side="right"), 0, len(self.patches) - 1)

    def profile(self, s: np.ndarray) -> np.ndarray:
        """True surface offset towards the vehicle at path coordinate ``s`` [m] (any shape)."""
        a = self.arrays()
        s = np.asarray(s, dtype=float)
        i = self.patch_index(s)
        mid = 0.5 * (a["start"][i] + a["end"][i])
        return a["offset"][i] + np.tan(a["tilt"][i]) * (s - mid)

    def check_travel(self, travel: float, where: str = "") -> None:
        if self.length < travel:
            raise SurfaceError(
                f"{where or self.name}: patches: the wall is {self.length:.3f} m long, shorter than "
                f"the episode's travel of {travel:.3f} m; add patches or shorten the episode")


_PATCH_KEYS = {"length", "friction", "offset", "tilt_deg"}
_DOC_KEYS = {"name", "patches", "procedural"}
_PROCEDURAL = {
    "rock": {"kind", "seed", "frictions", "friction_switch_s", "offset_std", "tilt_deg_std",
             "patch_length", "length", "slide_speed"},
    "flat": {"kind", "seed", "frictions", "patch_length", "length"},
    "step": {"kind", "seed", "frictions", "steps", "patch_length", "length"},
}


def _number(value: Any, where: str, *, positive: bool = False, nonneg: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SurfaceError(f"{where}: expected a finite number, got {value!r}")
    if positive and value <= 0:
        raise SurfaceError(f"{where}: must be > 0, got {value!r}")
    if nonneg and value < 0:
        raise SurfaceError(f"{where}: must be >= 0, got {value!r}")
    return float(value)


def _parse_patch(raw: Any, where: str) -> Patch:
    if not isinstance(raw, dict):
        raise SurfaceError(f"{where}: expected a mapping with keys {sorted(_PATCH_KEYS)}, got {raw!r}")
    unknown = sorted(set(raw) - _PATCH_KEYS)
    if unknown:
        raise SurfaceError(f"{where}: unknown key {unknown[0]!r} (expected {sorted(_PATCH_KEYS)})")
    for key in ("length", "friction"):
        if key not in raw:
            raise SurfaceError(f"{where}: missing key {key!r}")
    tilt = _number(raw.get("tilt_deg", 0.0), f"{where}.tilt_deg")
    if abs(tilt) >= 45:
        raise SurfaceError(f"{where}.tilt_deg: must be within (-45, 45) degrees, got {tilt!r}")
    return Patch(
        length=_number(raw["length"], f"{where}.length", positive=True),
        friction=_number(raw["friction"], f"{where}.friction", nonneg=True),
        offset=_number(raw.get("offset", 0.0), f"{where}.offset"),
        tilt_deg=tilt,
    )


def _frictions(raw: Any, where: str) -> list[float]:
    if not isinstance(raw, list) or not raw:
        raise SurfaceError(f"{where}: expected a non-empty list of frictions, got {raw!r}")
    return [_number(v, f"{where}[{i}]", nonneg=True) for i, v in enumerate(raw)]


def _range(raw: Any, where: str) -> tuple[float, float]:
    if isinstance(raw, (int, float)) and not isinstance(raw, bool):
        v = _number(raw, where, positive=True)
        return v, v
    if not isinstance(raw, list) or len(raw) != 2:
        raise SurfaceError(f"{where}: expected a length or [min, max], got {raw!r}")
    lo, hi = (_number(v, f"{where}[{i}]", positive=True) for i, v in enumerate(raw))
    if hi < lo:
        raise SurfaceError(f"{where}: max {hi} < min {lo}")
    return lo, hi


def expand_procedural(raw: Any, where: str) -> tuple[Patch, ...]:
    """Deterministically expand a ``procedural`` block into patches."""
    if not isinstance(raw, dict) or "kind" not in raw:
        raise SurfaceError(f"{where}: expected a mapping with a 'kind' ({sorted(_PROCEDURAL)})")
    kind = raw["kind"]
    if kind not in _PROCEDURAL:
        raise SurfaceError(f"{where}.kind: unknown kind {kind!r} (expected one of {sorted(_PROCEDURAL)})")
    unknown = sorted(set(raw) - _PROCEDURAL[kind])
    if unknown:
        raise SurfaceError(f"{where}: unknown key {unknown[0]!r} for kind {kind!r} "
                           f"(expected {sorted(_PROCEDURAL[kind])})")
    seed = raw.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise SurfaceError(f"{where}.seed: expected a non-negative integer, got {seed!r}")
    rng = np.random.default_rng(seed)
    frictions = _frictions(raw.get("frictions"), f"{where}.frictions")
    total = _number(raw.get("length", 3.0), f"{where}.length", positive=True)
    if kind == "flat":
        lo, hi = _range(raw.get("patch_length", [0.3, 0.8]), f"{where}.patch_length")
        patches, s, last = [], 0.0, None
        while s < total:
            choices = [f for f in frictions if f != last] or frictions
            mu = float(rng.choice(choices))
            length = float(rng.uniform(lo, hi))
            patches.append(Patch(length=round(length, 4), friction=mu))
            s += length
            last = mu
        return tuple(patches)
    if kind == "step":
        # patches of one friction drawn per wall, each after the first raised (step > 0:
        # towards the vehicle) or lowered by a height drawn from `steps` [m]
        heights = raw.get("steps")
        if not isinstance(heights, list) or not heights:
            raise SurfaceError(f"{where}.steps: expected a non-empty list of step heights [m]")
        heights = [_number(h, f"{where}.steps[{i}]") for i, h in enumerate(heights)]
        lo, hi = _range(raw.get("patch_length", [0.6, 1.0]), f"{where}.patch_length")
        mu = float(rng.choice(frictions))
        patches, s, offset = [], 0.0, 0.0
        while s < total:
            length = round(float(rng.uniform(lo, hi)), 4)
            patches.append(Patch(length=length, friction=mu, offset=round(offset, 5)))
            s += length
            offset += float(rng.choice(heights))
        return tuple(patches)
    # rock: a continuous piecewise-planar profile (knots on a mean-reverting random walk,
    # slopes bounded by the tilt spread) with friction re-drawn every `friction_switch_s`
    # of travel at the sliding speed.
    lo, hi = _range(raw.get("patch_length", [0.08, 0.2]), f"{where}.patch_length")
    offset_std = _number(raw.get("offset_std", 0.01), f"{where}.offset_std", nonneg=True)
    tilt_std = _number(raw.get("tilt_deg_std", 5.0), f"{where}.tilt_deg_std", nonneg=True)
    switch = _number(raw.get("friction_switch_s", 4.0), f"{where}.friction_switch_s", positive=True)
    speed = _number(raw.get("slide_speed", 0.2), f"{where}.slide_speed", positive=True)
    switch_len = switch * speed
    patches, s, h = [], 0.0, 0.0
    mu = float(rng.choice(frictions))
    next_switch = switch_len
    max_slope = math.tan(math.radians(min(3.0 * tilt_std, 30.0)))
    while s < total:
        length = round(float(rng.uniform(lo, hi)), 5)
        h_next = 0.6 * h + offset_std * float(rng.standard_normal())
        slope = float(np.clip((h_next - h) / length, -max_slope, max_slope))
        slope = float(np.clip(slope + math.tan(math.radians(tilt_std)) * 0.3 * float(rng.standard_normal()),
                              -max_slope, max_slope))
        h_next = h + slope * length
        if s >= next_switch:
            choices = [f for f in frictions if f != mu] or frictions
            mu = float(rng.choice(choices))
            next_switch += switch_len
        patches.append(Patch(length=length, friction=mu,
                             offset=0.5 * (h + h_next), tilt_deg=math.degrees(math.atan(slope))))
        s += length
        h = h_next
    return tuple(patches)


def parse_document(doc: Any, where: str) -> Surface:
    if not isinstance(doc, dict):
        raise SurfaceError(f"{where}: expected a mapping with keys {sorted(_DOC_KEYS)}, got {doc!r}")
    unknown = sorted(set(doc) - _DOC_KEYS)
    if unknown:
        raise SurfaceError(f"{where}: unknown key {unknown[0]!r} (expected {sorted(_DOC_KEYS)})")
    name = doc.get("name")
    if not isinstance(name, str) or not name:
        raise SurfaceError(f"{where}.name: expected a non-empty string, got {name!r}")
    where = f"{where} ({name})"
    if ("patches" in doc) == ("procedural" in doc):
        raise SurfaceError(f"{where}: give exactly one of 'patches' or 'procedural'")
    if "patches" in doc:
        raw = doc["patches"]
        if not isinstance(raw, list) or not raw:
            raise SurfaceError(f"{where}.patches: expected a non-empty list, got {raw!r}")
        patches = tuple(_parse_patch(p, f"{where}.patches[{i}]") for i, p in enumerate(raw))
    else:
        patches = expand_procedural(doc["procedural"], f"{where}.procedural")
    return Surface(name=name, patches=patches, spec=doc)


def parse_surfaces(text: str, source: str = "<string>") -> list[Surface]:
    """Parse a YAML stream of one or more surface documents."""
    try:
        docs = [d for d in yaml.safe_load_all(text) if d is not None]
    except yaml.YAMLError as exc:
        raise SurfaceError(f"{source}: not valid YAML: {str(exc).splitlines()[0]}") from None
    if not docs:
        raise SurfaceError(f"{source}: holds no surface document")
    surfaces = [parse_document(d, f"{source} document {i}") for i, d in enumerate(docs)]
    names = [s.name for s in surfaces]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise SurfaceError(f"{source}: surface name {dup[0]!r} appears more than once")
    return surfaces


def load_surfaces_file(path: str | Path) -> list[Surface]:
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise SurfaceError(f"{path}: cannot read surface file ({exc.strerror})") from None
    return parse_surfaces(text, str(path))


def surfaces_to_yaml(surfaces: list[Surface]) -> str:
    """Explicit patch form of surfaces (procedural ones expanded) as a YAML stream."""
    docs = [{"name": s.name, "patches": [
        {"length": p.length, "friction": p.friction, "offset": p.offset, "tilt_deg": p.tilt_deg}
        for p in s.patches]} for s in surfaces]
    return yaml.safe_dump_all(docs, sort_keys=False)
