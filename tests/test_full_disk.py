"""A disk that fills up mid-run: one line saying so, nothing published, and the run completes once
space is freed (generate: ``--resume``, to the same bytes as an uninterrupted run). The disk is a
small tmpfs mounted for the test (the tests run as root; elsewhere they skip, saying why)."""
from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
from contextlib import contextmanager
from pathlib import Path

import pytest
from typer.testing import CliRunner

from vicdata.cli import app

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[1]
FULL = "error: the disk is full"


def _can_mount() -> bool:
    if os.geteuid() != 0 or shutil.which("mount") is None:
        return False
    probe = Path("/tmp/vicdata-mount-probe")
    probe.mkdir(exist_ok=True)
    ok = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(probe)], capture_output=True).returncode == 0
    if ok:
        subprocess.run(["umount", str(probe)], check=True)
    return ok


pytestmark = pytest.mark.skipif(not _can_mount(), reason="needs root and tmpfs mounts (mount -t tmpfs) for a small disk")


@contextmanager
def small_disk(path: Path, size: str):
    path.mkdir(parents=True, exist_ok=True)
    subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)], check=True)
    try:
        yield path
    finally:
        subprocess.run(["umount", "-l", str(path)], check=True)


def _grow(path: Path, size: str = "256m") -> None:
    subprocess.run(["mount", "-o", f"remount,size={size}", str(path)], check=True)


def _full(result) -> None:
    """Exit 2 and one error line (beside the progress bar, which shares stderr), no traceback."""
    assert result.exit_code == 2, result.output
    assert result.output.count("error:") == 1 and FULL in result.output and "Traceback" not in result.output, \
        result.output


def _digest(root: Path) -> dict[str, str]:
    """The bytes of a dataset's data and metadata (provenance timings aside)."""
    files = [p for p in sorted(root.rglob("*")) if p.is_file() and p.name != "vicdata.json"]
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest() for p in files}


GENERATE = ["generate", "--surfaces", "train-flat", "--episodes", "6", "--duration", "4", "--batch-size", "1"]


def test_generate_on_a_full_disk_then_resume_gives_the_same_bytes(tmp_path):
    with small_disk(tmp_path / "disk", "600k") as disk:
        _full(runner.invoke(app, [*GENERATE, "--out", str(disk / "ds")]))
        assert not (disk / "ds").exists()
        assert any((disk / ".ds.partial" / "episodes").glob("ep-*.parquet"))     # finished episodes kept
        _grow(disk)
        resumed = runner.invoke(app, [*GENERATE, "--out", str(disk / "ds"), "--resume"])
        assert resumed.exit_code == 0, resumed.output
        fresh = runner.invoke(app, [*GENERATE, "--out", str(tmp_path / "fresh")])
        assert fresh.exit_code == 0, fresh.output
        assert _digest(disk / "ds") == _digest(tmp_path / "fresh")


def test_ingest_on_a_full_disk_publishes_nothing(tmp_path):
    log = ROOT / "datasets" / "flights-synthetic" / "flight-00.mcap"
    with small_disk(tmp_path / "disk", "300k") as disk:
        _full(runner.invoke(app, ["ingest", str(log), "--out", str(disk / "fl")]))
        assert not (disk / "fl").exists()
        _grow(disk)
        assert runner.invoke(app, ["ingest", str(log), "--out", str(disk / "fl")]).exit_code == 0


def test_train_bc_and_eval_on_a_full_disk_publish_nothing(tiny_dataset, tmp_path):
    with small_disk(tmp_path / "disk", "1m") as disk:
        (disk / "filler").write_bytes(b"\0" * (1024 * 1024 - 16 * 1024))      # leave about 16 kB
        _full(runner.invoke(app, ["train-bc", "--dataset", str(tiny_dataset), "--epochs", "2", "--out",
                                  str(disk / "m")]))
        assert not (disk / "m").exists()
        _full(runner.invoke(app, ["eval", "--policies", "teacher", "--surfaces", "train-flat", "--episodes", "1",
                                  "--duration", "4", "--out", str(disk / "e")]))
        assert not (disk / "e").exists()
        (disk / "filler").unlink()
        assert runner.invoke(app, ["eval", "--policies", "teacher", "--surfaces", "train-flat", "--episodes", "1",
                                   "--duration", "4", "--no-rollouts", "--out", str(disk / "e")]).exit_code == 0


def test_a_full_column_cache_falls_back_to_reading_without_it(tiny_dataset, tmp_path, monkeypatch):
    import numpy as np
    import warnings

    from vicdata.data import load as load_module
    from vicdata.data.load import load_dataset

    want = load_dataset(tiny_dataset, "all").numpy("observation.state")
    with small_disk(tmp_path / "home", "16k") as home:
        monkeypatch.setenv("VICDATA_HOME", str(home))
        monkeypatch.setattr(load_module, "_WARNED", set())
        with warnings.catch_warnings(record=True) as seen:
            warnings.simplefilter("always")
            got = load_dataset(tiny_dataset, "all").numpy("observation.state")
            load_dataset(tiny_dataset, "all").numpy("action")
        assert np.array_equal(got, want)
        messages = [str(w.message) for w in seen if "column cache cannot be written" in str(w.message)]
        assert len(messages) == 1 and "No space left on device" in messages[0], messages
