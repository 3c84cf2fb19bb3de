import pandas as pd
import pytest
from typer.testing import CliRunner

from vicdata.cli import app

REQUIRED = ["time", "pitch_deg", "pitch_error_deg", "position_error_m", "normal_error_m", "k_l", "k_a",
            "force_normal", "force_friction", "friction_true", "in_contact"]


def test_rollout_writes_table_and_plot(tmp_path):
    res = CliRunner().invoke(app, ["rollout", "--policy", "teacher", "--surfaces", "eval-3patch",
                                   "--seed", "0", "--out", str(tmp_path / "r")])
    assert res.exit_code == 0, res.output
    table = pd.read_parquet(tmp_path / "r" / "rollout.parquet")
    assert list(table.columns[:2]) == ["time", "s_tip"] and set(REQUIRED) <= set(table.columns)
    assert len(table) == 1500 and table["time"].iloc[1] == pytest.approx(0.01)
    assert table["in_contact"].dtype == bool and table["in_contact"].iloc[-500:].all()
    assert not table["in_contact"].iloc[:50].any()                     # free flight at the start
    assert (tmp_path / "r" / "rollout.png").stat().st_size > 10_000
    import json
    meta = json.loads((tmp_path / "r" / "rollout.json").read_text())
    assert meta["rollout"] == {"policy": "teacher", "surfaces": "eval-3patch", "seed": 0, "surface_index": 0}
    assert meta["sim"]["controller"]["k_a_range"] == [10.0, 24.0] and meta["terminated"] is False


@pytest.mark.parametrize("args, fragment", [
    (["--policy", "constant:1.5,0.5"], "KL=1.5 is outside [0, 1]"),
    (["--policy", "pid"], "policy 'pid': expected 'teacher', 'constant:KL,KA'"),
    (["--policy", "teacher", "--surfaces", "nowhere"], "neither a suite"),
    (["--policy", "teacher", "--surfaces", "BAD"], "document 0 (w): patches[0].friction: must be >= 0, got -0.1"),
    (["--policy", "teacher", "--surfaces", "SHORT"], "shorter than the episode's travel"),
    (["--policy", "teacher", "--surface-index", "3"], "surface_index 3: eval-3patch holds 1 surface(s)"),
])
def test_cli_errors_are_one_line_without_traceback(tmp_path, args, fragment):
    (tmp_path / "bad.yaml").write_text("name: w\npatches:\n- {length: 3, friction: -0.1}\n")
    (tmp_path / "short.yaml").write_text("name: w\npatches:\n- {length: 1, friction: 0.1}\n")
    args = [str(tmp_path / "bad.yaml") if a == "BAD" else str(tmp_path / "short.yaml") if a == "SHORT" else a
            for a in args]
    res = CliRunner().invoke(app, ["rollout", *args, "--out", str(tmp_path / "o")])
    assert res.exit_code == 2
    assert "Traceback" not in res.output
    lines = [line for line in res.output.strip().splitlines() if line]
    assert len(lines) == 1 and lines[0].startswith("error: ") and fragment in lines[0], res.output
    assert not (tmp_path / "o").exists()


def test_surfaces_command_lists_suites():
    res = CliRunner().invoke(app, ["surfaces"])
    assert res.exit_code == 0 and "heldout-rock" in res.output


@pytest.mark.parametrize("body, fragment", [
    ("generate:\n  surfaces: train-flat\n  episdoes: 3\n", ": generate: unknown key 'episdoes' (expected one of ["),
    ("generate:\n  surfaces: train-flat\n  episodes: three\n", ": generate.episodes: expected an integer, got 'three'"),
    ("generate:\n  surfaces: train-flat\n  episodes: 3\n  sim: {task: {duration: 6}}\n",
     ": generate.sim.task: unknown key 'duration'"),
    ("generate:\n  surfaces: train-flat\n", ": generate: missing key 'episodes'"),
])
def test_a_bad_recipe_is_one_line_naming_the_file_and_key(tmp_path, monkeypatch, body, fragment):
    """Breaks if a recipe's keys reach GenerateConfig unchecked (a TypeError that names no file)."""
    (tmp_path / "cat" / "broken").mkdir(parents=True)
    recipe = tmp_path / "cat" / "broken" / "recipe.yaml"
    recipe.write_text(body)
    monkeypatch.setenv("VICDATA_CATALOGUE", str(tmp_path / "cat"))
    res = CliRunner().invoke(app, ["generate", "--recipe", "broken", "--out", str(tmp_path / "o")])
    assert res.exit_code == 2 and "Traceback" not in res.output
    lines = [line for line in res.output.strip().splitlines() if line]
    assert len(lines) == 1 and lines[0].startswith(f"error: {recipe}{fragment}"), res.output
    assert not (tmp_path / "o").exists()
