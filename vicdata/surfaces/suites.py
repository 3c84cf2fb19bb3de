"""Named surface suites shipped with the package, and the one resolver every command uses."""
from __future__ import annotations

from importlib import resources
from pathlib import Path

from vicdata.surfaces.spec import Surface, SurfaceError, load_surfaces_file, parse_surfaces

_SUITE_DIR = resources.files("vicdata.surfaces") / "suites"
SUITES = ("train-flat", "train-step", "train-rock", "eval-3patch",
          "heldout-flat", "heldout-step", "heldout-rock")


def suite_names() -> list[str]:
    return list(SUITES)


def load_surfaces(name_or_path: str | Path) -> list[Surface]:
    """A suite name (``train-flat``) or the path of a YAML surface spec -> surfaces."""
    text = str(name_or_path)
    if text in SUITES:
        source = _SUITE_DIR / f"{text}.yaml"
        return parse_surfaces(source.read_text(), f"suite {text}")
    path = Path(text)
    if path.suffix.lower() in (".yaml", ".yml") or path.exists():
        return load_surfaces_file(path)
    raise SurfaceError(f"{text!r}: neither a suite ({', '.join(SUITES)}) nor a surface spec file")
