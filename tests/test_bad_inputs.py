"""What a new user mistypes: each is one line on stderr, exit 2, and nothing left behind."""
from __future__ import annotations

import os

import pytest
from typer.testing import CliRunner

from vicdata.cli import app

runner = CliRunner()


def _refused(args, cwd, expect: str) -> str:
    before = set(os.listdir(cwd))
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and expect in lines[0], result.output
    assert set(os.listdir(cwd)) == before, set(os.listdir(cwd)) - before       # nothing written, no .partial
    return lines[0]


@pytest.mark.parametrize("args, expect", [
    (["rollout", "--policy", "teacher", "--seed", "-1", "--out", "x"], "--seed -1: must be in [0, 2147483647]"),
    (["generate", "--surfaces", "train-flat", "--episodes", "2", "--duration", "-5", "--out", "x"],
     "Invalid value for '--duration': -5.0: must be in (0, 3600]"),
    (["eval", "--policies", "teacher", "--surfaces", "train-flat", "--duration", "0", "--out", "x"],
     "Invalid value for '--duration': 0.0: must be in (0, 3600]"),
    (["train-bc", "--dataset", "d", "--dagger", "-2", "--out", "x"], "--dagger -2: must be in [0, 1000]"),
    (["generate", "--surfaces", "train-flat", "--episodes", "2", "--executor", "ray", "--ray-address",
      "127.0.0.1:1", "--out", "x"], "--executor ray: nothing answers at 127.0.0.1:1"),
])
def test_a_bad_number_or_address_is_one_line(tmp_path, monkeypatch, args, expect):
    monkeypatch.chdir(tmp_path)
    _refused(args, tmp_path, expect)


def test_a_file_that_is_not_mcap_is_named_as_such(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "random.bin").write_bytes(os.urandom(4096))
    for args in (["inspect", "random.bin"], ["inspect", "random.bin", "--plot", "p.png"],
                 ["ingest", "random.bin", "--out", "ds"]):
        line = _refused(args, tmp_path, "random.bin: not an MCAP file (it starts with")
        assert "salvage" not in line


def test_a_yaml_syntax_error_gives_its_line_and_column(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "wall.yaml").write_text("name: x\npatches: [{length: 1.0, friction: 0.3\n")
    _refused(["surfaces", "wall.yaml"], tmp_path, "wall.yaml: not valid YAML/JSON: line 3, column 1: expected ',' or '}'")


def test_surfaces_refuses_a_wall_shorter_than_the_episode_as_rollout_does(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "short.yaml").write_text("name: short\npatches:\n- {length: 0.6, friction: 0.3}\n")
    checked = _refused(["surfaces", "short.yaml"], tmp_path, "shorter than the episode's travel of 2.250 m")
    flown = _refused(["rollout", "--policy", "teacher", "--surfaces", "short.yaml", "--out", "r"], tmp_path, "short")
    assert checked == flown
    result = runner.invoke(app, ["surfaces", "short.yaml", "--duration", "4"])
    assert result.exit_code == 0 and "short: 1 patches, 0.60 m" in result.output
