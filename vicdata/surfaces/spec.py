"""The user's surface spec: patches along the sliding path, or procedural terrain.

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

from vicdata import documents
from vicdata.errors import VicdataError


@dataclass(frozen=True)
class Patch:
    """One planar face of a wall, in order along the sliding path."""

    length: float
    """Along the sliding path [m], > 0."""
    friction: float
    """Coulomb friction coefficient, >= 0."""
    offset: float = 0.0
    """Along the normal [m]; > 0 moves the face towards the vehicle (a step up)."""
    tilt_deg: float = 0.0
    """About the lateral axis, within (-45, 45); > 0: the face comes towards the vehicle as one slides up."""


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


class SurfaceError(VicdataError):
    """An invalid surface spec; the message names the document, key and value."""


PatchLength = float | tuple[float, float]
"""A patch length [m], or the [min, max] range it is drawn from."""


@dataclass(frozen=True, kw_only=True)
class _Procedural:
    """The keys every procedural kind has: random patches of ``frictions`` up to ``length``."""

    kind: str
    frictions: tuple[float, ...]
    seed: int = 0
    length: float = 3.0


@dataclass(frozen=True, kw_only=True)
class _Flat(_Procedural):
    patch_length: PatchLength = (0.3, 0.8)


@dataclass(frozen=True, kw_only=True)
class _Step(_Procedural):
    steps: tuple[float, ...]
    """Step heights [m] drawn for each patch after the first (> 0: towards the vehicle)."""
    patch_length: PatchLength = (0.6, 1.0)


@dataclass(frozen=True, kw_only=True)
class _Rock(_Procedural):
    patch_length: PatchLength = (0.08, 0.2)
    offset_std: float = 0.01
    tilt_deg_std: float = 5.0
    friction_switch_s: float = 4.0
    slide_speed: float = 0.2


_PROCEDURAL = {"rock": _Rock, "flat": _Flat, "step": _Step}


@dataclass(frozen=True)
class _Document:
    """The keys of one surface document: a name and exactly one of patches or procedural."""

    name: str
    patches: tuple[Patch, ...] | None = None
    procedural: dict | None = None


def _number(value: float, where: str, *, positive: bool = False, nonneg: bool = False) -> float:
    """``value`` (a number already) if it is finite and in range; else an error naming ``where``."""
    if not math.isfinite(value):
        raise SurfaceError(f"{where}: expected a finite number, got {value!r}")
    if positive and value <= 0:
        raise SurfaceError(f"{where}: must be > 0, got {value!r}")
    if nonneg and value < 0:
        raise SurfaceError(f"{where}: must be >= 0, got {value!r}")
    return value


def _check_patch(patch: Patch, where: str) -> Patch:
    """``patch`` if its numbers are in range (the reader has checked their types)."""
    _number(patch.length, f"{where}.length", positive=True)
    _number(patch.friction, f"{where}.friction", nonneg=True)
    _number(patch.offset, f"{where}.offset")
    if abs(_number(patch.tilt_deg, f"{where}.tilt_deg")) >= 45:
        raise SurfaceError(f"{where}.tilt_deg: must be within (-45, 45) degrees, got {patch.tilt_deg!r}")
    return patch


def _range(value: PatchLength, where: str) -> tuple[float, float]:
    """A patch length or [min, max] as (min, max), both > 0."""
    lo, hi = (value, value) if isinstance(value, float) else value
    _number(lo, where, positive=True)
    _number(hi, where, positive=True)
    if hi < lo:
        raise SurfaceError(f"{where}: max {hi} < min {lo}")
    return lo, hi


def expand_procedural(raw: Any, source: str, path: str = "procedural") -> tuple[Patch, ...]:
    """Deterministically expand a ``procedural`` block (at ``path`` of ``source``) into patches."""
    where = documents.at(source, path)
    if not isinstance(raw, dict) or "kind" not in raw:
        raise SurfaceError(f"{where}: expected a mapping with a 'kind' ({sorted(_PROCEDURAL)})")
    kind = raw["kind"]
    if not isinstance(kind, str) or kind not in _PROCEDURAL:
        raise SurfaceError(f"{where}.kind: unknown kind {kind!r} (expected one of {sorted(_PROCEDURAL)})")
    spec = documents.from_dict(_PROCEDURAL[kind], raw, source, path, SurfaceError)
    seed = spec.seed
    if seed < 0:
        raise SurfaceError(f"{where}.seed: expected a non-negative integer, got {seed!r}")
    rng = np.random.default_rng(seed)
    if not spec.frictions:
        raise SurfaceError(f"{where}.frictions: expected a non-empty list of frictions")
    frictions = [_number(v, f"{where}.frictions[{i}]", nonneg=True) for i, v in enumerate(spec.frictions)]
    total = _number(spec.length, f"{where}.length", positive=True)
    if kind == "flat":
        lo, hi = _range(spec.patch_length, f"{where}.patch_length")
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
        if not spec.steps:
            raise SurfaceError(f"{where}.steps: expected a non-empty list of step heights [m]")
        heights = [_number(h, f"{where}.steps[{i}]") for i, h in enumerate(spec.steps)]
        lo, hi = _range(spec.patch_length, f"{where}.patch_length")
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
    lo, hi = _range(spec.patch_length, f"{where}.patch_length")
    offset_std = _number(spec.offset_std, f"{where}.offset_std", nonneg=True)
    tilt_std = _number(spec.tilt_deg_std, f"{where}.tilt_deg_std", nonneg=True)
    switch = _number(spec.friction_switch_s, f"{where}.friction_switch_s", positive=True)
    speed = _number(spec.slide_speed, f"{where}.slide_speed", positive=True)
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
    """The surface of one document (``where`` names it in errors)."""
    parsed = documents.from_dict(_Document, doc, where, error=SurfaceError)
    if not parsed.name:
        raise SurfaceError(f"{where}: name: expected a non-empty string, got ''")
    where = f"{where} ({parsed.name})"
    if (parsed.patches is None) == (parsed.procedural is None):
        raise SurfaceError(f"{where}: give exactly one of 'patches' or 'procedural'")
    if parsed.patches is not None:
        if not parsed.patches:
            raise SurfaceError(f"{where}: patches: expected a non-empty list, got []")
        patches = tuple(_check_patch(p, f"{where}: patches[{i}]") for i, p in enumerate(parsed.patches))
    else:
        patches = expand_procedural(parsed.procedural, where)
    return Surface(name=parsed.name, patches=patches, spec=doc)


def parse_surfaces(text: str, source: str = "<string>") -> list[Surface]:
    """Parse a YAML stream of one or more surface documents."""
    docs = documents.parse_all(text, source, SurfaceError)
    if not docs:
        raise SurfaceError(f"{source}: holds no surface document")
    surfaces = [parse_document(d, f"{source} document {i}") for i, d in enumerate(docs)]
    names = [s.name for s in surfaces]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise SurfaceError(f"{source}: surface name {dup[0]!r} appears more than once")
    return surfaces


def load_surfaces_file(path: str | Path) -> list[Surface]:
    """The surfaces of the YAML file ``path``."""
    return parse_surfaces(documents.read_text(path, SurfaceError, "surface file"), str(path))


def surfaces_to_yaml(surfaces: list[Surface]) -> str:
    """Explicit patch form of surfaces (procedural ones expanded) as a YAML stream."""
    docs = [{"name": s.name, "patches": [
        {"length": p.length, "friction": p.friction, "offset": p.offset, "tilt_deg": p.tilt_deg}
        for p in s.patches]} for s in surfaces]
    return yaml.safe_dump_all(docs, sort_keys=False)
