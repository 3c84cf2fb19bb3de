"""What a feature pipeline spec may hold, checked strictly (the engine is
:mod:`vicdata.features.pipeline`, the named sets :mod:`vicdata.features.catalogue`)."""
from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Literal

from vicdata import documents
from vicdata.errors import VicdataError

CONTACT_SOURCES = ("contact.normal", "contact.friction", "contact.lateral", "contact.moment", "contact.ratio")
"""Derived signals: the F/T wrench projected into the contact frame (needs ``wrench`` and
``quaternion``)."""
POWERS = (1, 2)
"""``power``: the raw value (1, default) or its square (2) before the low-pass — a low-passed
square is a running mean square, from which a model can form a running variance.
``highpass_hz``: subtract the signal's own first-order low-pass at this cutoff first (its
deviation from the recent mean; the reference starts at the first sample), so that a low-passed
square is a running variance about a slow mean that needs no subtraction by the model.
``divide_by`` (another feature's name), ``divide_power`` (1, 2), ``divide_floor`` (> 0): the
low-passed value divided by that feature's low-passed value (floored, to this power) — a ratio
of two forces does not scale with the stiffness that makes them (a force over its own slow mean
reads 1 in steady contact at any gain, 0 when the tool lifts off; a mean square over the squared
mean is 1 + the squared coefficient of variation).
``log_floor``: the natural log of the result, floored at this (0: off) — a running mean square
spans decades between a flat wall and rock, its log does not (and needs no large weights).
Order per feature: select, high-pass, power, low-pass, divide, log."""


@dataclass(frozen=True)
class FeatureSpec:
    """One feature of a pipeline spec: ``source`` (column ``index`` of a vector), then the
    optional high-pass, power and low-pass (0: off; see ``POWERS``)."""

    name: str
    source: str
    index: int = 0
    highpass_hz: float = 0.0
    cutoff_hz: float = 0.0
    power: Literal[1, 2] = 1
    divide_by: str | None = None
    divide_power: Literal[1, 2] = 1
    divide_floor: float = 0.0
    log_floor: float = 0.0


@dataclass(frozen=True)
class ToolSpec:
    """What the contact-frame projection needs of the tool (``contact.tool_params``)."""

    tool_mass: float
    tool_arm: float


@dataclass(frozen=True)
class HistorySpec:
    """A window over the features' own past: taps ``spacing_s`` apart over the last ``window_s``
    seconds (both multiples of the control period; ``window_s`` a multiple of ``spacing_s``)."""

    window_s: float
    spacing_s: float


@dataclass(frozen=True)
class PipelineSpec:
    """The keys of a pipeline spec (``FeaturePipeline`` keeps the spec itself as the dict it was)."""

    name: str
    features: tuple[FeatureSpec, ...]
    contact: ToolSpec
    version: int = 1
    doc: str = ""
    fps: float | None = None
    history: HistorySpec | None = None


class PipelineError(VicdataError):
    """An invalid pipeline spec, or inputs that lack what the pipeline needs."""


def history_taps(spec: dict | None, fps: float, source: str) -> tuple[int, int] | None:
    """(taps, stride) of a ``history`` spec at ``fps``, checked; None without one."""
    if spec is None:
        return None
    window, spacing = float(spec["window_s"]), float(spec["spacing_s"])
    stride = round(spacing * fps)
    if not spacing > 0 or stride < 1 or abs(stride - spacing * fps) > 1e-6:
        raise PipelineError(f"{source}: history.spacing_s: expected a multiple of the control period "
                            f"(1/{fps:g} s), got {spec['spacing_s']!r}")
    taps = round(window / spacing)
    if not window > 0 or abs(taps * spacing - window) > 1e-9 * max(1.0, window):
        raise PipelineError(f"{source}: history.window_s: expected a positive multiple of spacing_s "
                            f"({spacing:g} s), got {spec['window_s']!r}")
    return taps + 1, stride


def validate_spec(spec, source: str = "pipeline spec") -> dict:
    """A copy of the pipeline spec ``spec``, checked strictly (``source`` names it in errors)."""
    parsed = documents.from_dict(PipelineSpec, spec, source, error=PipelineError)
    if not parsed.features:
        raise PipelineError(f"{source}: features: expected a non-empty list")
    names = set()
    for i, f in enumerate(parsed.features):
        where = f"{source}: features[{i}]"
        if f.name in names:
            raise PipelineError(f"{where}.name: {f.name!r} appears twice")
        names.add(f.name)
        for key in ("cutoff_hz", "highpass_hz", "log_floor", "divide_floor"):
            if getattr(f, key) < 0:
                raise PipelineError(f"{where}.{key}: expected a number >= 0, got {spec['features'][i][key]!r}")
        if f.divide_by is not None:
            if f.divide_by not in [g.name for g in parsed.features] or f.divide_by == f.name:
                raise PipelineError(f"{where}.divide_by: {f.divide_by!r} is not another feature of this pipeline")
            if not f.divide_floor > 0:
                raise PipelineError(f"{where}.divide_floor: expected a number > 0 with divide_by "
                                    f"(the divisor's floor), got {f.divide_floor!r}")
        if f.index < 0:
            raise PipelineError(f"{where}.index: expected an integer >= 0, got {f.index!r}")
    return copy.deepcopy(spec)
