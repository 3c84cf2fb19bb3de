"""Named surface suites shipped with the package, and the one resolver every command uses."""
from __future__ import annotations

from importlib import resources
from pathlib import Path

from vicdata.surfaces.spec import Surface, SurfaceError, load_surfaces_file, parse_surfaces

_SUITE_DIR = resources.files("vicdata.surfaces") / "suites"
SUITES = ("train-flat", "train-step", "train-rock", "eval-3patch",
          "heldout-flat", "heldout-step", "heldout-rock", "val-flat", "val-step", "val-rock")
"""``val-*``: 8 validation walls per training family (training frictions and step heights, new
terrain seeds): where teachers, students and checkpoints are chosen; never reported as held-out."""


def suite_names() -> list[str]:
    return list(SUITES)


def load_surfaces(name_or_path: str | Path) -> list[Surface]:
    """A suite name (``train-flat``) or the path of a YAML surface spec -> surfaces; several
    joined with ``+`` (``train-flat+train-rock``) -> their surfaces in that order."""
    text = str(name_or_path)
    if "+" in text and text not in SUITES and not Path(text).exists():
        surfaces = [s for part in text.split("+") for s in load_surfaces(part)]
        names = [s.name for s in surfaces]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise SurfaceError(f"{text!r}: surface names repeat across the joined sets: {dup}")
        return surfaces
    if text in SUITES:
        source = _SUITE_DIR / f"{text}.yaml"
        return parse_surfaces(source.read_text(), f"suite {text}")
    path = Path(text)
    if path.suffix.lower() in (".yaml", ".yml") or path.exists():
        return load_surfaces_file(path)
    raise SurfaceError(f"{text!r}: neither a suite ({', '.join(SUITES)}) nor a surface spec file")
