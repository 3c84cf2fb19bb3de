"""Two writers, one reader: a second run to the same output refuses in one line, a killed run
leaves no lock behind, and a reader never sees a half-written dataset."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from vicdata.cli import app
from vicdata.data.load import load_dataset
from vicdata.data.publish import OutputBusy, writer_lock
from vicdata.data.validate import validate

runner = CliRunner()
GENERATE = ["generate", "--surfaces", "train-flat", "--episodes", "6", "--batch-size", "1", "--duration", "4"]


def _start(out: Path, *extra: str) -> subprocess.Popen:
    env = {**os.environ, "HF_HUB_OFFLINE": "1"}
    return subprocess.Popen([sys.executable, "-m", "vicdata.cli", *GENERATE, "--out", str(out), *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)


def _wait_for(path: Path, proc: subprocess.Popen, timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    while not path.exists():
        assert proc.poll() is None, proc.communicate()
        assert time.monotonic() < deadline, f"{path} never appeared"
        time.sleep(0.05)


def test_the_lock_refuses_a_second_holder_and_goes_with_the_first(tmp_path):
    out = tmp_path / "ds"
    with writer_lock(out, "generate"):
        with pytest.raises(OutputBusy, match=rf"{out}: vicdata generate \(pid {os.getpid()}\) is writing it now"):
            with writer_lock(out, "eval"):
                pass
    assert not (tmp_path / ".ds.lock").exists()
    with writer_lock(out, "eval"):                          # free again
        pass


def test_a_second_generate_to_the_same_out_refuses_and_the_first_completes(tmp_path):
    out = tmp_path / "ds"
    first = _start(out)
    _wait_for(tmp_path / ".ds.lock", first)
    second = runner.invoke(app, [*GENERATE, "--out", str(out)])
    assert second.exit_code == 2
    lines = second.output.strip().splitlines()
    assert len(lines) == 1 and "is writing it now; wait for it to end" in lines[0] and "generate (pid" in lines[0]
    assert first.wait(timeout=300) == 0, first.communicate()
    assert validate(out) == [] and len(load_dataset(out, "all").episode_slices()) == 6


def test_a_killed_run_leaves_no_lock_and_a_reader_never_sees_half_a_dataset(tmp_path):
    out = tmp_path / "ds"
    first = _start(out)
    episodes = tmp_path / ".ds.partial" / "episodes"
    _wait_for(episodes, first)
    while not any(episodes.iterdir()):                      # the first episode is done
        assert first.poll() is None, first.communicate()
        time.sleep(0.01)
    first.send_signal(signal.SIGKILL)
    first.wait()
    assert not out.exists()                                 # nothing published
    resume = _start(out, "--resume")
    seen = set()
    while resume.poll() is None:                            # read while --resume completes it
        try:
            seen.add(len(load_dataset(out, "all").episode_slices()))
        except Exception as exc:                            # noqa: BLE001 - only "not there yet" is allowed
            assert not out.exists() or "no such" in str(exc).lower(), exc
        time.sleep(0.02)
    assert resume.returncode == 0, resume.communicate()
    seen.add(len(load_dataset(out, "all").episode_slices()))
    assert seen == {6}
    assert not (tmp_path / ".ds.lock").exists()
