"""Wall surfaces: the YAML spec, procedural terrain and named suites."""
from vicdata.surfaces.spec import Patch, Surface, SurfaceError, parse_surfaces, load_surfaces_file
from vicdata.surfaces.suites import SUITES, load_surfaces, suite_names

__all__ = [
    "Patch", "Surface", "SurfaceError", "parse_surfaces", "load_surfaces_file",
    "SUITES", "load_surfaces", "suite_names",
]
