import os

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("MUJOCO_GL", "egl")
# session fixtures too write under a data home of the test session's own (never ~/.cache)
import tempfile  # noqa: E402
os.environ["VICDATA_HOME"] = SESSION_HOME = tempfile.mkdtemp(prefix="vicdata-test-home-")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

from vicdata.config import SimConfig  # noqa: E402
from vicdata.surfaces import parse_surfaces  # noqa: E402


def flat_wall(mu: float, length: float = 3.0):
    return parse_surfaces(f"name: flat-{mu}\npatches:\n- {{length: {length}, friction: {mu}}}\n")[0]


@pytest.fixture
def nominal() -> SimConfig:
    """The default configuration without per-episode randomisation."""
    return SimConfig().replace(randomisation=dict(enabled=False))


def data_table(root):
    """A dataset's (first) data file as one Arrow table."""
    import pyarrow.parquet as pq
    from pathlib import Path

    return pq.read_table(sorted(Path(root).glob("data/chunk-*/file-*.parquet"))[0])


def window(table, t0, t1):
    m = (table["time"] >= t0) & (table["time"] < t1)
    return table[m]


__all__ = ["flat_wall", "window", "data_table", "np"]


@pytest.fixture(autouse=True)
def _vicdata_home(tmp_path_factory, monkeypatch):
    """Every test gets its own data home: nothing reads or writes ~/.cache."""
    monkeypatch.setenv("VICDATA_HOME", str(tmp_path_factory.mktemp("vicdata-home")))


TINY = dict(surfaces="train-flat", episodes=5, seed=7, sim={"task": {"duration_s": 5.0}}, batch_size=2)


@pytest.fixture(scope="session")
def tiny_dataset(tmp_path_factory):
    """A small generated dataset shared by the dataset tests (5 episodes x 500 frames)."""
    from vicdata.generate import GenerateConfig, generate

    out = tmp_path_factory.mktemp("tiny") / "tiny"
    generate(GenerateConfig(**TINY), out, progress=False)
    return out


@pytest.fixture(scope="session")
def bc_dataset(tmp_path_factory):
    """A small train-flat teacher dataset for behaviour cloning (20 episodes x 12 s)."""
    from vicdata.generate import GenerateConfig, generate

    out = tmp_path_factory.mktemp("bc") / "bc-flat"
    generate(GenerateConfig(surfaces="train-flat", episodes=20, seed=1, sim={"task": {"duration_s": 12.0}}),
             out, progress=False)
    return out


@pytest.fixture(scope="session")
def bc_student(bc_dataset, tmp_path_factory):
    from vicdata.learn.bc import BCConfig, train_bc

    out = tmp_path_factory.mktemp("models") / "bc"
    return train_bc(BCConfig(dataset=str(bc_dataset), epochs=150, seed=0), out, progress=False), out


@pytest.fixture(scope="session")
def ray_session():
    """One local Ray instance for the whole test session (Ray's local_mode is gone)."""
    import ray

    ray.init(num_cpus=2, include_dashboard=False, logging_level="ERROR", log_to_driver=False)
    yield ray
    ray.shutdown()


def truth_at(truth, t, key):
    """A synthesised flight's true ``key`` at times ``t`` [s from its start]."""
    k = np.clip(np.searchsorted(truth["time"], t), 0, len(truth["time"]) - 1)
    return truth[key][k]


def steady_slide(truth, ds, ep):
    """(t, true friction coefficient, frames sliding up in contact away from a patch edge) of
    an ingested episode ``ep`` of the synthesised flight ``truth``."""
    t = ep["start_time"] - truth["t0"] + np.arange(ep["length"]) / 100.0
    mu = truth_at(truth, t, "friction")
    steady = np.convolve(np.r_[0, np.diff(mu) != 0].astype(float), np.ones(41), "same") == 0
    vref = ds.numpy("observation.reference_velocity")[:, 2]
    sliding = (truth_at(truth, t, "contact_force") > 0.5) & (vref > 0.5 * vref.max()) & steady
    return t, mu, sliding
