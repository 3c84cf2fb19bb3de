"""Software in the loop: the ONNX and C exports flown in the simulator's closed loop, the C on the
vehicle's harness (real-time loop, adversarial inputs) and on aarch64 under qemu."""
from __future__ import annotations

import copy
import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from vicdata.cli import app
from vicdata.deploy import harness
from vicdata.deploy.onboard import pack_inputs
from vicdata.deploy.sil import compare
from vicdata.policies.exported import CRunner, ExportPolicy, read_export, run_episode
from vicdata.policies.factory import parse_policy
from vicdata.sim.batched import run_batch
from vicdata.surfaces import load_surfaces

ROOT = Path(__file__).resolve().parents[1]
EXPORT = ROOT / "models" / "bc-force-all" / "export"
runner = CliRunner()
needs_cc = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler (cc) on this machine")


@needs_cc
def test_eval_flies_both_exports_and_they_agree_with_the_student(tmp_path):
    result = runner.invoke(app, ["eval", "--policies", "onnx:bc-force-all", "--policies", "c:bc-force-all",
                                 "--policies", "bc-force-all", "--surfaces", "heldout-flat", "--episodes", "1",
                                 "--no-rollouts", "--out", str(tmp_path / "e")])
    assert result.exit_code == 0, result.output
    table = pd.read_csv(tmp_path / "e" / "metrics.csv").set_index("policy")
    assert list(table.index) == ["onnx:bc-force-all", "c:bc-force-all", "bc-force-all"]
    for metric in ("reward", "position_rmse_m", "attitude_rmse_deg"):
        ref = table.loc["bc-force-all", metric]
        for engine in ("onnx:bc-force-all", "c:bc-force-all"):
            assert abs(table.loc[engine, metric] - ref) <= 0.01 * abs(ref), (engine, metric)


@needs_cc
def test_closed_loop_parity_per_episode_on_rock():
    table = compare("bc-force-all", "bc-force-all", "heldout-rock", 1)
    assert list(table["engine"]) == ["onnx", "c"]
    assert table["ok"].all(), table.T
    assert (table["gain_rel_first_2s"] <= 1e-4).all() and (table["gain_rel_after"] <= 1e-2).all()


class _OwnSafety:
    """Commands full stiffness but applies its own gains (as an export does)."""
    name = "own"
    applies_safety_layer = True

    def __init__(self, applied):
        self.applied = np.asarray(applied, dtype=float)
        self.last_applied = None

    def act(self, obs):
        b = len(obs["time"])
        self.last_applied = np.tile(self.applied, (b, 1))
        return np.ones((b, 2))


def test_the_simulator_applies_a_policys_own_gains_not_its_command():
    walls = load_surfaces("heldout-flat")[:1]
    r = run_batch(walls, [0], _OwnSafety([0.2, 0.3]))[0]
    np.testing.assert_allclose(r.steps["gains"][1:], np.tile([0.2, 0.3], (len(r.steps["gains"]) - 1, 1)))
    np.testing.assert_allclose(r.steps["action"], 1.0)                 # the command is what the reward prices
    held = run_batch(walls, [0], _OwnSafety([np.nan, 2.0]))[0]
    np.testing.assert_allclose(held.steps["gains"][1:, 0], 0.5)         # non-finite: the start's gain held
    np.testing.assert_allclose(held.steps["gains"][1:, 1], 1.0)         # clipped to [0, 1]


@needs_cc
def test_rollout_flies_the_c_export(tmp_path):
    result = runner.invoke(app, ["rollout", "--policy", "c:bc-force-all", "--surfaces", "heldout-step",
                                 "--out", str(tmp_path / "r")])
    assert result.exit_code == 0, result.output
    assert result.output.startswith("c:bc-force-all on heldout-step-0:")


@needs_cc
def test_an_export_policy_pickles_to_a_worker_and_acts_the_same():
    policy = ExportPolicy("c", EXPORT)
    clone = copy.deepcopy(policy)                  # through __getstate__ / __setstate__, as pickling does
    r1 = run_batch(load_surfaces("heldout-rock")[:1], [3], policy)[0]
    r2 = run_batch(load_surfaces("heldout-rock")[:1], [3], clone)[0]
    np.testing.assert_array_equal(r1.steps["gains"], r2.steps["gains"])


def _copy(tmp_path) -> Path:
    out = tmp_path / "export"
    shutil.copytree(EXPORT, out)
    return out


@pytest.mark.parametrize("damage, message", [
    (lambda d: (d / "policy.json").unlink(), "not an export directory (no policy.json)"),
    (lambda d: (d / "policy.json").write_text("{not json"), "policy.json: not valid JSON: line 1, column 2"),
    (lambda d: (d / "policy.json").write_text(json.dumps({**json.loads((d / "policy.json").read_text()),
                                                          "format": "other 2"})), "format 'other 2', expected"),
    (lambda d: (d / "policy.json").write_text(json.dumps(_relayout(json.loads((d / "policy.json").read_text())))),
     "an export for another input layout"),
    (lambda d: (d / "policy.onnx").write_bytes(b"\0garbage"), "onnxruntime cannot load it"),
])
def test_a_broken_export_is_one_line(tmp_path, damage, message):
    d = _copy(tmp_path)
    damage(d)
    result = runner.invoke(app, ["rollout", "--policy", f"onnx:{d}", "--out", str(tmp_path / "r")])
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], result.output
    assert not (tmp_path / "r").exists()


def _relayout(doc: dict) -> dict:
    doc["inputs"][0] = {**doc["inputs"][0], "size": doc["inputs"][0]["size"] + 1}
    return doc


def test_a_missing_compiler_is_one_line(tmp_path, monkeypatch):
    monkeypatch.setenv("CC", "/nonexistent/cc")
    result = runner.invoke(app, ["rollout", "--policy", f"c:{_copy(tmp_path)}", "--out", str(tmp_path / "r")])
    assert result.exit_code == 2
    assert result.output.strip() == ("error: no C compiler '/nonexistent/cc' on this machine: install one "
                                     "(Debian: apt-get install gcc) or set CC to fly or check a C export")


def _recorded(doc):
    steps = run_batch(load_surfaces("heldout-rock")[:1], [1], parse_policy("bc-force-all"))[0].steps
    return pack_inputs(doc["inputs"], steps)


@needs_cc
def test_the_harness_replays_as_the_library_and_holds_under_adversarial_inputs(tmp_path):
    doc = read_export(EXPORT)
    binary = harness.build(EXPORT, tmp_path / "harness")
    rows = _recorded(doc)[:400]
    np.testing.assert_allclose(harness.replay(binary, rows, tmp_path), run_episode(CRunner(EXPORT), rows), rtol=1e-6)
    worst = harness.adversarial(binary, doc, 20_000, seed=3)
    assert worst["steps"] == 20_000
    assert worst["non_finite_outputs"] == worst["outside_range"] == worst["slew_violations"] == 0
    loop = harness.clock(binary, rows, tmp_path, 0.2, doc["fps"])
    assert loop["ticks"] == 20 and 0 < loop["p50_ns"] <= loop["p99_ns"] <= loop["max_ns"]


AARCH64 = ("aarch64-linux-gnu-gcc", "qemu-aarch64")


@pytest.mark.skipif(any(shutil.which(t) is None for t in AARCH64),
                    reason="aarch64 cross toolchain absent (Debian: apt-get install gcc-aarch64-linux-gnu qemu-user)")
def test_the_c_export_on_aarch64_under_qemu_matches_x86(tmp_path):
    doc = read_export(EXPORT)
    rows = _recorded(doc)
    native = harness.replay(harness.build(EXPORT, tmp_path / "x86" / "harness"), rows, tmp_path / "x86")
    arm = harness.build(EXPORT, tmp_path / "arm" / "harness", cc="aarch64-linux-gnu-gcc", extra=("-static",))
    assert arm.read_bytes()[18] == 183                   # ELF e_machine: EM_AARCH64
    got = harness.replay(arm, rows, tmp_path / "arm", runner=("qemu-aarch64",))
    assert got.shape == native.shape == (len(rows), 2)
    np.testing.assert_allclose(got, native, rtol=1e-5)
