"""vicdata: dataset-centric learning of variable impedance control for aerial sliding."""
import os as _os

# dm_control picks a rendering backend at import; this package never needs a window.
_os.environ.setdefault("MUJOCO_GL", "egl")

from vicdata.version import __version__


def _register_gym() -> None:
    try:
        import gymnasium
    except ImportError:  # pragma: no cover - gymnasium is a dependency
        return
    if "vicdata/WallSlide-v0" not in gymnasium.registry:
        gymnasium.register(id="vicdata/WallSlide-v0", entry_point="vicdata.sim.gym_env:WallSlideEnv")


_register_gym()


def load_dataset(name_or_path, split: str = "train", columns=None, generate: bool = True):
    """Load a vicdata (or any LeRobot v3.0) dataset by catalogue name or path; see
    :func:`vicdata.data.load.load_dataset`.

    A catalogue dataset that is not on this machine yet is generated from its recipe first
    (as ``vicdata generate --recipe NAME`` would, with a progress bar; the simulation is
    deterministic, so every machine gets the same frames); ``generate=False`` raises instead."""
    from vicdata.data.load import NotGenerated, load_dataset as _load
    try:
        return _load(name_or_path, split=split, columns=columns)
    except NotGenerated as missing:
        if not generate:
            raise
        import sys
        from vicdata.data.generate import generate as _generate
        from vicdata.data.load import read_recipe
        recipe = read_recipe(missing.name)
        print(f"vicdata: generating the catalogue dataset {missing.name!r} ({recipe.episodes} episodes) "
              f"into {missing.path}", file=sys.stderr)
        _generate(recipe, missing.path)
        return _load(name_or_path, split=split, columns=columns)


def __getattr__(name):
    """``vicdata.Student`` (``from_pretrained`` / ``save_pretrained``), imported on first use so
    that ``import vicdata`` stays light."""
    if name == "Student":
        from vicdata.learn.student import Student
        return Student
    raise AttributeError(f"module 'vicdata' has no attribute {name!r}")


__all__ = ["Student", "load_dataset", "__version__"]
