"""vicdata: dataset-centric learning of variable impedance control for aerial sliding."""
import importlib
import os as _os

# dm_control picks a rendering backend at import; this package never needs a window.
_os.environ.setdefault("MUJOCO_GL", "egl")

import gymnasium  # noqa: E402

from vicdata.version import __version__  # noqa: E402

if "vicdata/WallSlide-v0" not in gymnasium.registry:
    gymnasium.register(id="vicdata/WallSlide-v0", entry_point="vicdata.sim.gym_env:WallSlideEnv")

_ON_FIRST_USE = {"load_dataset": "vicdata.api", "Student": "vicdata.policies.student"}
"""``vicdata.load_dataset`` (:func:`vicdata.api.load_dataset`) and ``vicdata.Student``
(``from_pretrained`` / ``save_pretrained``), imported on first use so that ``import vicdata``
stays light."""


def __getattr__(name):
    if name in _ON_FIRST_USE:
        return getattr(importlib.import_module(_ON_FIRST_USE[name]), name)
    raise AttributeError(f"module 'vicdata' has no attribute {name!r}")


__all__ = ["Student", "load_dataset", "__version__"]
