"""Exports of the onboard step (ONNX, C): parity with the Python student, the interface, failures."""
import json
import re
from pathlib import Path

import numpy as np
import onnx
import pytest
import torch
from typer.testing import CliRunner

from vicdata.cli import app
from vicdata.data.load import load_dataset
from vicdata.deploy.export import export_policy, load_student
from vicdata.policies.exported import CRunner, OnnxRunner, run_episode
from vicdata.deploy.onboard import from_student, pack_inputs, python_gains
from vicdata.features.pipeline import FeaturePipeline
from vicdata.policies.student import MLP, Student

EVERY_CONTACT = {
    "name": "every-contact", "version": 1,
    "contact": {"tool_mass": 0.005, "tool_arm": 0.45},
    "features": [
        {"name": "normal_lp", "source": "contact.normal", "cutoff_hz": 5.0},
        {"name": "friction", "source": "contact.friction"},
        {"name": "lateral_lp", "source": "contact.lateral", "cutoff_hz": 3.0},
        {"name": "ratio_lp", "source": "contact.ratio", "cutoff_hz": 5.0},
        {"name": "moment_y", "source": "contact.moment", "index": 1},
        {"name": "moment_z_lp", "source": "contact.moment", "index": 2, "cutoff_hz": 8.0},
        {"name": "pitch_rate_lp", "source": "angular_velocity", "index": 1, "cutoff_hz": 5.0},
        {"name": "accel_x", "source": "imu_accel", "index": 0},
        {"name": "gain_k_l", "source": "gains", "index": 0},
        {"name": "normal_sq_slow", "source": "contact.normal", "power": 2, "cutoff_hz": 0.5},
        {"name": "ratio_sq", "source": "contact.ratio", "power": 2},
        {"name": "pitch_rate_sq_slow", "source": "angular_velocity", "index": 1, "power": 2, "cutoff_hz": 0.5},
        {"name": "normal_error_hp_sq_slow", "source": "position_error", "index": 0, "highpass_hz": 0.5, "power": 2,
         "cutoff_hz": 0.5},
        {"name": "normal_hp", "source": "contact.normal", "highpass_hz": 2.0},
        # ratios and logs of filtered values (divide_by, log_floor)
        {"name": "normal_rel", "source": "contact.normal", "divide_by": "normal_slow", "divide_floor": 0.3},
        {"name": "normal_slow", "source": "contact.normal", "cutoff_hz": 0.5},
        {"name": "normal_cv_log", "source": "contact.normal", "power": 2, "cutoff_hz": 0.5, "divide_by": "normal_slow",
         "divide_power": 2, "divide_floor": 0.3, "log_floor": 1e-3},
        {"name": "normal_error_var_log", "source": "position_error", "index": 0, "highpass_hz": 0.5, "power": 2,
         "cutoff_hz": 0.5, "log_floor": 1e-10},
    ],
}


def _episodes(dataset, step, episodes=(0, 3)):
    ds = load_dataset(dataset, "all")
    out = []
    for e in episodes:
        sl = ds.episode_slices()[e]
        out.append({i["signal"]: ds.numpy(f"observation.{i['signal']}")[sl] for i in step.inputs})
    return out


def _parity(model_dir, dataset, tmp_path):
    """Max relative difference of the ONNX and the C export from the Python student."""
    export_policy(model_dir, ["onnx", "c"], tmp_path / "export")
    student = load_student(model_dir)
    step = from_student(student)
    worst = {"onnx": 0.0, "c": 0.0}
    runners = {"onnx": OnnxRunner(tmp_path / "export"), "c": CRunner(tmp_path / "export")}
    for signals in _episodes(dataset, step):
        ref = python_gains(student, step, signals)
        rows = pack_inputs(step.inputs, signals)
        assert len(rows) >= 400
        for name, runner in runners.items():
            got = run_episode(runner, rows)
            worst[name] = max(worst[name], float((np.abs(got - ref) / np.abs(ref)).max()))
    return worst, ref


def test_shipped_student_exports_agree_with_python_at_every_step(tiny_dataset, tmp_path):
    worst, ref = _parity("models/bc-force-all", tiny_dataset, tmp_path)
    assert worst["onnx"] <= 1e-4 and worst["c"] <= 1e-4, worst
    # physical units after the safety layer: inside the controller's ranges, and moving
    assert 20 <= ref[:, 0].min() and ref[:, 0].max() <= 150 and 10 <= ref[:, 1].min() <= ref[:, 1].max() <= 24
    assert ref[:, 0].std() > 1.0


def test_motion_candidate_exports_agree_with_python_at_every_step(tiny_dataset, tmp_path):
    """research/candidates/bc-motion-all (a candidate, not shipped): two towers stored as one MLP of
    64 over 13 inputs, three logged variances (0.5, 0.1 and 5 Hz) and the normal velocity as measured."""
    worst, ref = _parity("research/candidates/bc-motion-all", tiny_dataset, tmp_path)
    assert worst["onnx"] <= 1e-4 and worst["c"] <= 1e-4, worst
    assert 20 <= ref[:, 0].min() and ref[:, 0].max() <= 150 and ref[:, 0].std() > 1.0
    c = (tmp_path / "export" / "vicdata_policy.c").read_text()
    assert "static const float W0[64][13]" in c and "x[11] = logf(fmaxf(s[11], 1.00000001e-10f));" in c
    assert "raw[12] = in[9];   /* velocity_normal */" in c


def test_trained_history_window_candidate_exports_agree_over_whole_episodes(tiny_dataset, tmp_path):
    """research/candidates/bc-window-all-s0 (the student with memory, trained by DAgger; not
    shipped): 88 inputs over the last second, its exports equal Python to 1e-5 relative."""
    worst, ref = _parity("research/candidates/bc-window-all-s0", tiny_dataset, tmp_path)
    assert worst["onnx"] <= 1e-5 and worst["c"] <= 1e-5, worst
    assert ref[:, 0].std() > 1.0
    assert json.loads((tmp_path / "export" / "policy.json").read_text())["n_state"] == 8 + 6 + 800


def test_towered_candidate_with_a_logged_variance_exports_and_agrees(tiny_dataset, tmp_path):
    """research/candidates/bc-towers-all (a candidate, not shipped): two towers stored as one MLP
    of 64, a high-passed square and its log; the exports agree with Python and the C carries the log."""
    worst, ref = _parity("research/candidates/bc-towers-all", tiny_dataset, tmp_path)
    assert worst["onnx"] <= 1e-4 and worst["c"] <= 1e-4, worst
    assert ref[:, 0].std() > 1.0
    c = (tmp_path / "export" / "vicdata_policy.c").read_text()
    assert "static const float W0[64][10]" in c and "x[9] = logf(fmaxf(s[9], 1.00000001e-10f));" in c


def test_filtered_student_and_every_contact_component_agree(bc_student, tiny_dataset, tmp_path):
    _, model_dir = bc_student                             # paper6: low-pass features
    worst, _ = _parity(model_dir, tiny_dataset, tmp_path / "a")
    assert worst["onnx"] <= 1e-4 and worst["c"] <= 1e-4, worst
    torch.manual_seed(3)                                  # a random network over every contact output
    pipe = FeaturePipeline(EVERY_CONTACT, 100.0)
    mlp = MLP(len(pipe.names))
    ds = load_dataset(tiny_dataset, "all")               # normalised by the data's own statistics, so
    sl = ds.episode_slices()[0]                          # that every feature moves the gains
    x = pipe.transform({k: ds.numpy(f"observation.{k}")[sl] for k in pipe.sources})
    assert np.isfinite(x).all() and (x.std(0) > 0).all()
    mlp.mean.copy_(torch.as_tensor(x.mean(0), dtype=torch.float32))
    mlp.std.copy_(torch.as_tensor(x.std(0), dtype=torch.float32))
    cfg = {"name": "every", "architecture": {"type": "mlp", "inputs": len(pipe.names), "hidden": [32, 32, 32],
                                             "outputs": 2}, "pipeline": pipe.to_dict(),
           "output_filter": {"cutoff_hz": 2.0}}
    Student(mlp, pipe, cfg).save_pretrained(tmp_path / "every")
    worst, _ = _parity(tmp_path / "every", tiny_dataset, tmp_path / "b")
    assert worst["onnx"] <= 1e-4 and worst["c"] <= 1e-4, worst


def test_ridge_baseline_exports_agree(bc_dataset, tiny_dataset, tmp_path):
    from vicdata.learn.bc import BCConfig, train_bc

    train_bc(BCConfig(dataset=str(bc_dataset), model="sklearn-ridge"), tmp_path / "ridge", progress=False)
    worst, _ = _parity(tmp_path / "ridge", tiny_dataset, tmp_path)
    assert worst["onnx"] <= 1e-4 and worst["c"] <= 1e-4, worst


def test_c_interface_is_c99_with_math_h_only_and_onnx_carries_the_document(tmp_path):
    doc = export_policy("models/bc-force-all", ["onnx", "c"], tmp_path / "e")
    h = (tmp_path / "e" / "vicdata_policy.h").read_text()
    c = (tmp_path / "e" / "vicdata_policy.c").read_text()
    assert f"#define VICDATA_POLICY_N_INPUTS {doc['n_inputs']}" in h and f"#define VICDATA_POLICY_N_STATE {doc['n_state']}" in h
    assert "void vicdata_policy_reset(float *state);" in h
    assert "void vicdata_policy_step(const float *inputs, float *state, float gains[2]);" in h
    assert re.findall(r"#include\s*<([^>]+)>", c) == ["math.h"] and "malloc" not in c
    assert "static const float W0[32][8]" in c and "raw[7] = (normal) * (normal);" in c    # paper6-force: 8 features, a square
    model = onnx.load(str(tmp_path / "e" / "policy.onnx"))
    assert [i.name for i in model.graph.input] == ["inputs", "state"]
    assert [o.name for o in model.graph.output] == ["gains", "state_out"]
    props = {p.key: p.value for p in model.metadata_props}
    stored = json.loads((tmp_path / "e" / "policy.json").read_text())
    assert json.loads(props["vicdata_policy"])["inputs"] == stored["inputs"]
    gains = next(e for e in stored["state"] if e["name"] == "applied_gains")
    assert stored["initial_state"][gains["offset"]:gains["offset"] + 2] == [0.5, 0.5]
    assert len(stored["initial_state"]) == stored["n_state"]
    assert [i["signal"] for i in stored["inputs"]] == ["angular_velocity", "attitude_error", "position_error",
                                                     "linear_velocity", "wrench", "quaternion"]
    # a C program of its own: reset, then one tick from the first recorded frame's layout
    main = tmp_path / "e" / "main.c"
    main.write_text('#include <stdio.h>\n#include "vicdata_policy.h"\nint main(void) {\n'
                    "  float in[VICDATA_POLICY_N_INPUTS] = {0}, s[VICDATA_POLICY_N_STATE], g[2];\n"
                    f"  in[{doc['n_inputs'] - 4}] = 1.0f;  /* identity attitude */\n"
                    "  vicdata_policy_reset(s); vicdata_policy_step(in, s, g);\n"
                    '  printf("%.6f %.6f\\n", g[0], g[1]); return 0; }\n')
    import subprocess
    exe = tmp_path / "e" / "main"
    subprocess.run(["cc", "-std=c99", "-Wall", "-Werror", "-o", str(exe), str(main),
                    str(tmp_path / "e" / "vicdata_policy.c"), "-lm"], check=True)
    k_l, k_a = map(float, subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.split())
    runner = OnnxRunner(tmp_path / "e")
    x = np.zeros(doc["n_inputs"], dtype=np.float32)
    x[doc["n_inputs"] - 4] = 1.0
    g, _ = runner.step(x, runner.reset())
    assert (k_l, k_a) == pytest.approx((float(g[0]), float(g[1])), rel=1e-5)


def test_unexportable_inputs_give_one_line(tmp_path, bc_student):
    runner = CliRunner()
    for args, fragment in [
        (["teacher"], "reads privileged simulator state"),
        (["constant:0.5,0.5"], "not a trained model directory"),
        ([str(tmp_path / "none")], "not a model directory"),
        (["models/bc-force-all", "--format", "tflite"], "--format tflite: expected onnx, c or onnx,c"),
    ]:
        res = runner.invoke(app, ["export-policy", *args, "--out", str(tmp_path / "x")])
        assert res.exit_code == 2 and "Traceback" not in res.output, res.output
        assert len(res.output.strip().splitlines()) == 1 and fragment in res.output, res.output
    # unwritable output: a file where the directory should go
    (tmp_path / "file").write_text("x")
    res = runner.invoke(app, ["export-policy", "models/bc-force-all", "--out", str(tmp_path / "file" / "e")])
    assert res.exit_code == 2 and "cannot write there" in res.output and len(res.output.strip().splitlines()) == 1
    # a model that reads privileged signals (the simulator's friction) cannot be exported
    _, model_dir = bc_student
    student = load_student(model_dir)
    spec = student.pipeline.to_dict()
    spec["features"][0] = {"name": "mu", "source": "privileged_friction"}
    Student(student.module, FeaturePipeline(spec), dict(student.config, name="privileged", pipeline=spec)).save_pretrained(
        tmp_path / "privileged")
    res = runner.invoke(app, ["export-policy", str(tmp_path / "privileged"), "--out", str(tmp_path / "p")])
    assert res.exit_code == 2 and "['privileged_friction'], which a vehicle does not measure" in res.output
    assert len(res.output.strip().splitlines()) == 1 and not (tmp_path / "p").exists()
    # a broken model directory (weights missing) is named
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "config.json").write_text(Path(model_dir / "config.json").read_text())
    res = runner.invoke(app, ["export-policy", str(broken), "--out", str(tmp_path / "y")])
    assert res.exit_code == 2 and "model.safetensors" in res.output and not (tmp_path / "y").exists()


def test_replay_tabulates_and_plots_policy_against_applied_gains(tiny_dataset, tmp_path):
    export_policy("models/bc-force-all", ["c"], tmp_path / "c-only")
    for policy, engine in (("models/bc-force-all", "python"), (str(tmp_path / "c-only"), "C")):
        out = tmp_path / engine
        res = CliRunner().invoke(app, ["replay", policy, "--dataset", str(tiny_dataset), "--out", str(out),
                                       "--episodes", "0,2"])
        assert res.exit_code == 0, res.output
        assert f"({engine})" in res.output and (out / "replay.png").stat().st_size > 10_000
        import pandas as pd
        table = pd.read_csv(out / "replay.csv")
        assert sorted(table.episode.unique()) == [0, 2] and {"k_l_applied", "k_a_applied"} <= set(table.columns)
    a, b = pd.read_csv(tmp_path / "python" / "replay.csv"), pd.read_csv(tmp_path / "C" / "replay.csv")
    np.testing.assert_allclose(a.k_l_policy, b.k_l_policy, rtol=1e-4)


def test_committed_export_of_the_shipped_student_is_current(tmp_path):
    export_policy("models/bc-force-all", ["onnx", "c"], tmp_path / "now")
    shipped = Path("models/bc-force-all/export")
    for name in ("vicdata_policy.c", "vicdata_policy.h"):
        assert (tmp_path / "now" / name).read_text() == (shipped / name).read_text(), name
    a = onnx.load(str(tmp_path / "now" / "policy.onnx"))
    b = onnx.load(str(shipped / "policy.onnx"))
    assert [n.op_type for n in a.graph.node] == [n.op_type for n in b.graph.node]
    for x, y in zip(a.graph.initializer, b.graph.initializer):
        np.testing.assert_array_equal(onnx.numpy_helper.to_array(x), onnx.numpy_helper.to_array(y))


def test_history_window_student_exports_agree_over_whole_episodes(tiny_dataset, tmp_path):
    """A student with memory (``paper6-force-window``: 8 features now and 0.1 ... 1.0 s ago, 88
    network inputs): its C and ONNX exports carry the window's delay line in the state and equal
    the Python student at every tick of whole episodes (relative 1e-5 on the physical gains)."""
    torch.manual_seed(5)
    pipe = FeaturePipeline.named("paper6-force-window")
    assert pipe.history == (11, 10) and len(pipe.names) == 88
    mlp = MLP(len(pipe.names))
    ds = load_dataset(tiny_dataset, "all")
    sl = ds.episode_slices()[0]
    x = pipe.transform({k: ds.numpy(f"observation.{k}")[sl] for k in pipe.sources})
    mlp.mean.copy_(torch.as_tensor(x.mean(0), dtype=torch.float32))
    mlp.std.copy_(torch.as_tensor(np.maximum(x.std(0), 1e-3), dtype=torch.float32))
    with torch.no_grad():                                  # the past taps alone move the gains
        mlp.body[0].weight[:, :8] = 0.0
        mlp.body[0].weight[:, 8:] *= 4.0
    cfg = {"name": "window", "architecture": {"type": "mlp", "inputs": 88, "hidden": [32, 32, 32], "outputs": 2},
           "pipeline": pipe.to_dict(), "output_filter": {"cutoff_hz": 2.0}}
    Student(mlp, pipe, cfg).save_pretrained(tmp_path / "window")
    worst, ref = _parity(tmp_path / "window", tiny_dataset, tmp_path)
    assert worst["onnx"] <= 1e-5 and worst["c"] <= 1e-5, worst
    assert ref[:, 0].std() > 0.5                          # the gains move with the past
    doc = json.loads((tmp_path / "export" / "policy.json").read_text())
    step = from_student(load_student(tmp_path / "window"))
    line = next(s for s in doc["state"] if s["name"] == "history_line")
    assert doc["history_window"] == {"taps": 11, "stride": 10, "spacing_s": 0.1}
    assert line["size"] == 100 * 8 and line["offset"] + line["size"] == doc["n_state"] == step.n_state == 8 + 6 + 800
    assert "static const float W0[32][88]" in (tmp_path / "export" / "vicdata_policy.c").read_text()
