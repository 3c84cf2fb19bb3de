"""vicdata eval: same seed same numbers, workers do not matter, unseen surfaces, bad input."""
import pandas as pd
import pytest
from typer.testing import CliRunner

from vicdata.cli import app
from vicdata.data.validate import validate
from vicdata.evaluation.run import EvalConfig, evaluate
from vicdata.policies.factory import expand_policies

WALL = """name: unseen
patches:
  - {length: 0.9, friction: 0.07}
  - {length: 0.9, friction: 0.66, offset: 0.004, tilt_deg: 2.0}
  - {length: 1.2, friction: 0.3}
"""


def test_eval_unseen_surfaces_mixed_policies_deterministic_and_worker_independent(tmp_path):
    (tmp_path / "wall.yaml").write_text(WALL)
    cfg = dict(policies=("models/bc-force-all", "teacher", "constant:0.5,0.5"),
               surfaces=(str(tmp_path / "wall.yaml"), "eval-3patch"), episodes=2, sim={"task": {"duration_s": 8.0}})
    a = evaluate(EvalConfig(**cfg), tmp_path / "a", progress=False)
    b = evaluate(EvalConfig(**cfg, workers=2), tmp_path / "b", progress=False)
    assert (tmp_path / "a" / "metrics.csv").read_text() == (tmp_path / "b" / "metrics.csv").read_text()
    assert len(a) == 3 * 2 * 2 and a.equals(b)
    for col in ("policy", "surface", "episode", "position_rmse_m", "attitude_rmse_deg", "out_of_contact_s",
                "reward", "reward_action", "unstable"):
        assert col in a.columns
    # the action-change term: exactly 0 for a constant, a cost for a controller that moves its gains
    by = a.groupby("policy")["reward_action"]
    assert (by.get_group("const mid k_l / mid k_a") == 0.0).all()
    assert (by.get_group("bc-force-all") < 0).all() and (by.get_group("teacher") <= 0).all()
    assert set(a["surface_family"]) == {"wall", "eval-3patch"}
    assert not a["unstable"].any() and (a["error"].fillna("") == "").all()
    for name in ("summary.md", "scatter.png", "histories.png"):
        assert (tmp_path / "a" / name).stat().st_size > 1000
    assert validate(tmp_path / "a" / "rollouts") == []
    assert "## wall" in (tmp_path / "a" / "summary.md").read_text()
    c = evaluate(EvalConfig(**{**cfg, "seed": 1}), tmp_path / "c", progress=False)
    assert not c["reward"].equals(a["reward"])


def test_grid_expands_to_nine_constant_controllers():
    grid = expand_policies(["grid", "teacher"])
    assert len(grid) == 10 and grid[0] == "constant:0,0" and grid[8] == "constant:1,1" and grid[9] == "teacher"


@pytest.mark.parametrize("args, fragment", [
    (["--policies", "no/such/model"], "policy 'no/such/model': not a model directory"),
    (["--surfaces", "heldout-moon"], "neither a suite"),
    (["--episodes", "0"], "--episodes 0: must be in [1, 1000000]"),
    (["--out", "FILE/sub"], "output directory is not writable"),
    (["--sim", "{randomisation"], "--sim: neither a readable YAML/JSON file nor inline JSON"),
    (["--sim", '{"randomisation": {"friction": 0.2}}'], "friction"),
])
def test_invalid_inputs_fail_in_one_line_before_any_rollout(tmp_path, args, fragment):
    (tmp_path / "FILE").write_text("x")
    base = {"--policies": "teacher", "--surfaces": "eval-3patch", "--episodes": "1", "--out": str(tmp_path / "o")}
    for k, v in zip(args[::2], args[1::2]):
        base[k] = str(tmp_path / v) if v == "FILE/sub" else v
    res = CliRunner().invoke(app, ["eval", *[t for kv in base.items() for t in kv]])
    assert res.exit_code == 2 and "Traceback" not in res.output
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and fragment in lines[0], res.output
    assert not (tmp_path / "o" / "metrics.csv").exists()


def test_a_crashing_controller_is_recorded_and_the_others_go_on(tmp_path, monkeypatch):
    import vicdata.policies.constant as constant

    def boom(self, observation):
        raise RuntimeError("actuator fault")

    monkeypatch.setattr(constant.ConstantPolicy, "act", boom)
    table = evaluate(EvalConfig(policies=("constant:0.5,0.5", "teacher"), surfaces=("eval-3patch",), episodes=1,
                                sim={"task": {"duration_s": 6.0}}), tmp_path / "x", progress=False)
    crashed = table[table["policy"] == "const mid k_l / mid k_a"]
    assert crashed["unstable"].all() and crashed["error"].str.contains("actuator fault").all()
    assert crashed["reward_action"].isna().all()
    assert pd.notna(table[table["policy"] == "teacher"]["reward"]).all()
    assert "actuator fault" in (tmp_path / "x" / "summary.md").read_text()


def test_paired_differences_in_the_summary_are_in_the_columns_units():
    """Position RMSE is stored in metres and shown in millimetres: its paired difference too."""
    import types

    import pandas as pd

    from vicdata.evaluation.metrics import METRICS
    from vicdata.evaluation.report import summary_markdown

    rows = []
    for pol, extra in (("student", 2.0 ** -7), ("const low k_l / mid k_a", 0.0)):     # 7.8125 mm, exactly
        for e in range(6):
            row = {m: 1.0 for m in METRICS}
            row.update(policy=pol, surface_family="walls", surface=f"w{e}", episode=e, seed=e, unstable=False,
                       error="", position_rmse_m=0.0625 * (e + 1) + extra, reward=-10.0 - e)
            rows.append(row)
    text = summary_markdown(pd.DataFrame(rows), types.SimpleNamespace(episodes=6, seed=0))
    line = next(x for x in text.splitlines() if x.strip().startswith("- pos. RMSE [mm]"))
    assert "student − const low k_l / mid k_a: +7.81 ± 0 (paired, n = 6)" in line, line
