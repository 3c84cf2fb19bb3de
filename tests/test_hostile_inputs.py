"""Hostile numbers: every numeric key of an ingest mapping and of ``--sim`` has a range, no dataset
is published with NaN or infinities, a flight log whose clock goes back is not folded into one
episode, and the evaluation's plots say when there is not enough data instead of failing."""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from mcap_ros2.writer import Writer
from typer.testing import CliRunner

from vicdata.cli import app
from vicdata.config import ConfigError, SimConfig
from vicdata.data.lerobot_v3 import DatasetFiles, NonFiniteData
from vicdata.data.load import load_dataset
from vicdata.data.publish import staged_dataset
from vicdata.data.validate import validate
from vicdata.flight import ros_messages as ros
from vicdata.flight.ingest import ingest
from vicdata.flight.mapping import DATATYPES, DEFAULT, MappingError, load_mapping
from vicdata.flight.mcap_io import LogError

runner = CliRunner()


def _write_log(path, back_at=None, back_s=3.0, header_only=(), n=1000, reorder=(), nan_at=()):
    """A 100 Hz log of ``n`` frames (t from 100 s): hover, then contact from 2 s on (normal force 5 N).
    ``back_at``: from this frame on the clock reads ``back_s`` less (every topic's header and log
    time, or only the header stamps of the roles in ``header_only``). ``reorder``: frames whose
    wrench message is recorded 5 ms late (after the next one); ``nan_at``: frames whose F/T force
    reads NaN."""
    topics = DEFAULT["topics"]
    with open(path, "wb") as f:
        w = Writer(f)
        sch = {r: w.register_msgdef(DATATYPES[r], ros.msgdef(DATATYPES[r]))
               for r in ("odometry", "imu", "wrench", "reference")}
        held = None
        for k in range(n):
            t = 100.0 + k / 100
            jumped = back_at is not None and k >= back_at
            log_t = t - back_s if jumped and not header_only else t
            force = np.nan if k in nan_at else 5.0 if k >= 200 else 0.0
            for role, make in (("odometry", lambda s: ros.odometry(s, [-0.6, 0, 1 + 0.001 * k], [1, 0, 0, 0],
                                                                   [0, 0, 0.1], [0, 0, 0])),
                               ("imu", lambda s: ros.imu(s, [0, 0, 0], [0, 0, 9.81])),
                               ("wrench", lambda s: ros.wrench(s, [force, 0.0, 0.049, 0.0, -0.022, 0.0])),
                               ("reference", lambda s: ros.pose_stamped(s, [-0.6, 0, 1 + 0.001 * k], [1, 0, 0, 0]))):
                stamp = t - back_s if jumped and (not header_only or role in header_only) else t
                ns = int(round(log_t * 1e9))
                if role == "wrench" and k in reorder:
                    held = (make(stamp), ns)
                    continue
                w.write_message(topics[role], sch[role], make(stamp), log_time=ns, publish_time=ns)
                if role == "wrench" and held is not None and k - 1 in reorder:
                    w.write_message(topics[role], sch[role], held[0], log_time=ns + 5_000_000,
                                    publish_time=ns + 5_000_000)
                    held = None
        w.finish()
    return path


def _refused(args, cwd: Path, *expect: str, keep=()) -> str:
    """``args`` exits 2 with one line holding every ``expect``; nothing is added to ``cwd`` and the
    files ``keep`` are byte for byte as before."""
    before = set(os.listdir(cwd))
    kept = {p: Path(p).read_bytes() for p in keep}
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.output
    for e in expect:
        assert e in lines[0], (e, lines[0])
    assert set(os.listdir(cwd)) == before, set(os.listdir(cwd)) - before    # no out, no .partial, no lock
    assert all(Path(p).read_bytes() == b for p, b in kept.items())
    return lines[0]


@pytest.fixture(scope="module")
def plain_log(tmp_path_factory):
    return _write_log(tmp_path_factory.mktemp("logs") / "plain.mcap", n=600)


# -- 1. ranges of the ingest mapping --------------------------------------------------------

@pytest.mark.parametrize("text, key, expect", [
    ("tool: {tool_mass: 1e308}\n", "tool.tool_mass", "expected a number in [0, 100], got 1e+308"),
    ("fps: 1e308\n", "fps", "expected a number in [1, 10000], got 1e+308"),
])
def test_ingest_refuses_a_mapping_number_out_of_range_in_one_line(plain_log, tmp_path, monkeypatch, text, key, expect):
    monkeypatch.chdir(tmp_path)
    Path("m.yaml").write_text(text)
    _refused(["ingest", str(plain_log), "--mapping", "m.yaml", "--out", "ds"], tmp_path,
             f"m.yaml: {key}: {expect}", keep=[plain_log, "m.yaml"])
    _refused(["ingest", str(plain_log), "--mapping", "m.yaml", "--out", "ds", "--force"], tmp_path, f"m.yaml: {key}: ")


@pytest.mark.parametrize("text, fragment", [
    ("fps: 99.5\n", "fps: expected a whole number of frames per second, got 99.5"),
    ("fps: 0\n", "fps: expected a number in [1, 10000], got 0"),
    ("dropout_factor: 0.5\n", "dropout_factor: expected a number in (1, 1000], got 0.5"),
    ("contact_threshold: -1\n", "contact_threshold: expected a number in (0, 1000], got -1"),
    ("approach_s: .inf\n", "approach_s: expected a number in [0, 3600], got inf"),
    ("ft_mount: {rpy_deg: [0, 400, 0]}\n", "ft_mount.rpy_deg: expected 3 numbers in [-360, 360], got [0, 400, 0]"),
    ("ft_mount: {translation: [0, 0, 1e9]}\n", "ft_mount.translation: expected 3 numbers in [-10, 10]"),
    ("surface_mount: {rpy_deg: [0, .nan, 0]}\n", "surface_mount.rpy_deg: expected 3 numbers in [-360, 360]"),
    ("tool: {tip: [0.6, 0, .nan]}\n", "tool.tip: expected 3 numbers in [-10, 10], got [0.6, 0, nan]"),
    ("tool: {tool_arm: -0.45}\n", "tool.tool_arm: expected a number in [0, 10], got -0.45"),
    ("tool: {pole_length: 0}\n", "tool.pole_length: expected a number in (0, 10], got 0"),
    ("gain_ranges: {k_a: [24, 10]}\n", "gain_ranges.k_a: expected [low, high] with low < high, got [24, 10]"),
    ("gain_ranges: {k_l: [-5, 150]}\n", "gain_ranges.k_l: expected 2 numbers in [0, 100000], got [-5, 150]"),
    ("ft_tare: {window_s: [0, .inf]}\n", "ft_tare: expected auto, none or {window_s: [t0, t1]}"),
])
def test_every_numeric_mapping_key_has_a_range(tmp_path, text, fragment):
    (tmp_path / "m.yaml").write_text(text)
    with pytest.raises(MappingError) as err:
        load_mapping(tmp_path / "m.yaml")
    assert str(err.value) == f"{tmp_path / 'm.yaml'}: {fragment}" or str(err.value).startswith(
        f"{tmp_path / 'm.yaml'}: {fragment}"), str(err.value)
    assert "\n" not in str(err.value)


def test_a_mapping_at_the_edges_of_its_ranges_is_read_as_given(tmp_path):
    (tmp_path / "m.yaml").write_text("fps: 200.0\ndropout_factor: 1000\ntool: {tool_mass: 0, tip: [-10, 0, 10]}\n"
                                     "ft_mount: {rpy_deg: [-360, 0, 360]}\n")
    m = load_mapping(tmp_path / "m.yaml")
    assert m["fps"] == 200 and isinstance(m["fps"], int)
    assert m["tool"]["tool_mass"] == 0.0 and m["tool"]["tip"] == [-10.0, 0.0, 10.0]


# -- 1. ranges of the simulation config (--sim, recipes, the Python API) ------------------------

def test_eval_refuses_a_friction_spread_that_makes_friction_negative(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _refused(["eval", "--policies", "teacher", "--surfaces", "train-flat", "--episodes", "1",
              "--sim", '{"randomisation": {"friction_rel": 5}}', "--out", "ev"], tmp_path,
             "--sim: randomisation.friction_rel: expected a number in [0, 1), got 5")


@pytest.mark.parametrize("sim, fragment", [
    ({"vehicle": {"mass": 1e308}}, "vehicle.mass: expected a number in (0, 1000], got 1e+308"),
    ({"vehicle": {"tool_mass": 5.0}}, "vehicle.tool_mass: expected less than the vehicle's mass (4.5 kg), got 5"),
    ({"task": {"physics_dt": 0.5}}, "task.physics_dt: expected a number in (0, 0.01], got 0.5"),
    ({"task": {"physics_dt": 0.01, "control_hz": 200}}, "task.physics_dt: expected at most one control period"),
    ({"task": {"init_attitude_offset_deg": [0, 270, 0]}}, "task.init_attitude_offset_deg: expected 3 numbers in [-180, 180]"),
    ({"randomisation": {"delay_s": [0.04, 0.02]}}, "randomisation.delay_s: expected [low, high] with low <= high"),
    ({"randomisation": {"mass_rel": 1.0}}, "randomisation.mass_rel: expected a number in [0, 1), got 1"),
    ({"randomisation": {"contact_stiffness_rel": -0.1}}, "randomisation.contact_stiffness_rel: expected a number in [0, 1)"),
    ({"contact": {"impedance": 1.0}}, "contact.impedance: expected a number in (0, 1), got 1"),
    ({"controller": {"k_l_range": [150, 20]}}, "controller.k_l_range: expected [low, high] with low < high"),
    ({"actuator": {"lag_s": 0}}, "actuator.lag_s: expected a number in (0, 1], got 0"),
    ({"actuator": {"model": "magic"}}, "actuator.model: expected 'delay' or 'lag', got 'magic'"),
    ({"termination": {"max_tilt_deg": -1}}, "termination.max_tilt_deg: expected a number in (0, 180]"),
    ({"reward": {"contact_floor_n": 0}}, "reward.contact_floor_n: expected a number in (0, 1000], got 0"),
])
def test_every_numeric_sim_field_has_a_range_named_where_it_was_given(sim, fragment):
    with pytest.raises(ConfigError) as err:
        SimConfig.from_dict(sim, "--sim", "")
    assert str(err.value).startswith(f"--sim: {fragment}"), str(err.value)
    with pytest.raises(ConfigError) as err:                     # a recipe's section names the file and path
        SimConfig.from_dict(sim, "datasets/x/recipe.yaml", "generate.sim")
    assert str(err.value).startswith(f"datasets/x/recipe.yaml: generate.sim.{fragment}"), str(err.value)


def test_the_python_api_refuses_what_the_command_line_refuses():
    with pytest.raises(ConfigError, match=r"^RandomisationConfig\.friction_rel: expected a number in \[0, 1\), got 1$"):
        SimConfig().replace(randomisation=dict(friction_rel=1.0))
    cfg = SimConfig().replace(randomisation=dict(friction_rel=0.99), task=dict(duration_s=3600))
    assert cfg.randomisation.friction_rel == 0.99 and SimConfig.from_dict(cfg.to_dict()) == cfg


def test_the_shipped_flight_like_overrides_and_recipes_are_within_range():
    from vicdata.sim.sensors import FLIGHT_LIKE
    import yaml

    SimConfig.from_dict(FLIGHT_LIKE, "FLIGHT_LIKE")
    recipes = sorted(Path(__file__).parents[1].glob("datasets/*/recipe.yaml"))
    assert recipes
    for r in recipes:
        SimConfig.from_dict((yaml.safe_load(r.read_text()).get("generate") or {}).get("sim") or {}, str(r), "generate.sim")


# -- 2. no dataset is published with non-finite values --------------------------------------

FEATURES = {"observation.state": {"dtype": "float32", "shape": [2], "names": ["a", "b"]},
            "action": {"dtype": "float32", "shape": [2], "names": ["k_l", "k_a"]},
            "next.done": {"dtype": "bool", "shape": [1], "names": None}}


def _episode(t=5, state=None, action=None):
    done = np.zeros(t, dtype=bool)
    done[-1] = True
    return {"observation.state": np.ones((t, 2)) if state is None else state,
            "action": np.full((t, 2), 0.5) if action is None else action, "next.done": done}


def test_the_writer_refuses_a_nan_naming_column_episode_and_frame_and_publishes_nothing(tmp_path):
    out = tmp_path / "ds"
    action = np.full((5, 2), 0.5)
    action[3, 1] = np.inf
    action[4, 0] = np.nan
    with pytest.raises(NonFiniteData) as err:
        with staged_dataset(out) as final:
            files = DatasetFiles(final, FEATURES, fps=100)
            files.add_episode(_episode(), task="t")
            files.add_episode(_episode(action=action), task="t")
            files.finish()
    msg = str(err.value)
    assert msg.startswith(f"{out}: column 'action' holds 2 non-finite value(s) in episode 1, the first (inf) "
                          "at frame 3"), msg
    assert os.listdir(tmp_path) == []                        # no output, no .ds.partial


def test_rollouts_inside_an_output_are_named_by_the_output(tmp_path):
    out = tmp_path / "ev"
    with pytest.raises(NonFiniteData) as err:
        with staged_dataset(out) as final:
            final.mkdir(parents=True)
            with staged_dataset(final / "rollouts") as inner:
                DatasetFiles(inner, FEATURES, fps=100).add_episode(_episode(state=np.full((5, 2), -np.inf)), "t")
    assert str(err.value).startswith(f"{out / 'rollouts'}: column 'observation.state' holds 10 non-finite"), str(err.value)
    assert os.listdir(tmp_path) == []


def test_ingest_refuses_a_non_finite_feature_and_leaves_nothing(plain_log, tmp_path, monkeypatch):
    from vicdata.features.pipeline import FeaturePipeline

    monkeypatch.chdir(tmp_path)
    transform = FeaturePipeline.transform

    def broken(self, signals):                 # a feature that overflows on the 7th frame
        x = transform(self, signals)
        x[7, 0] = np.inf
        return x

    monkeypatch.setattr(FeaturePipeline, "transform", broken)
    _refused(["ingest", str(plain_log), "--out", "ds"], tmp_path,
             "ds: column 'observation.state' holds", "in episode 0, the first (inf) at frame 7", keep=[plain_log])


def test_an_ingested_log_with_dropped_nan_samples_stores_finite_values_only(tmp_path):
    path = tmp_path / "nan.mcap"
    _write_log(path, n=600, nan_at=(300, 301, 450))
    prov = ingest([path], tmp_path / "ds")
    assert prov["logs"][0]["nonfinite"] == {"wrench": 3}
    ds = load_dataset(tmp_path / "ds", "all")
    for name, f in ds.features.items():
        if f["dtype"].startswith("float"):
            assert np.isfinite(ds.numpy(name)).all(), name
    assert validate(tmp_path / "ds") == []


def _nonfinite_dataset(root: Path) -> Path:
    """A dataset written with non-finite columns allowed, as another tool might write it."""
    files = DatasetFiles(root, FEATURES, fps=100, nonfinite_ok=("action", "observation.state"))
    files.add_episode(_episode(t=4, action=np.full((4, 2), np.nan)), task="t")
    files.add_episode(_episode(t=3, state=np.full((3, 2), np.inf), action=np.full((3, 2), np.nan)), task="t")
    files.finish()
    return root


def test_validate_reports_all_nan_actions_and_all_inf_state_by_column_and_count(tmp_path):
    root = _nonfinite_dataset(tmp_path / "bad")
    problems = validate(root)
    action = [p for p in problems if "column 'action'" in p]
    state = [p for p in problems if "column 'observation.state'" in p]
    assert len(action) == 1 and "holds 14 non-finite value(s) of 14 (the first, nan, in episode 0 at frame 0)" in action[0]
    assert len(state) == 1 and "holds 6 non-finite value(s) of 14 (the first, inf, in episode 1 at frame 0)" in state[0]
    result = runner.invoke(app, ["validate", str(root)])
    assert result.exit_code == 1 and "column 'action' holds 14 non-finite" in result.output
    files = DatasetFiles(tmp_path / "good", FEATURES, fps=100)
    files.add_episode(_episode(), task="t")
    files.finish()
    assert validate(tmp_path / "good") == []


# -- 3. a flight log whose clock goes back -------------------------------------------------------

def test_a_log_whose_recorder_clock_goes_back_is_refused_naming_log_topic_and_time(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _write_log(tmp_path / "back.mcap", back_at=500)
    line = _refused(["ingest", "back.mcap", "--out", "ds"], tmp_path,
                    "back.mcap: topic /vicdata/", "the recorder clock (log time) goes back 2.990 s at 4.990 s into "
                    "the log (to 2.000 s)", "--salvage", keep=["back.mcap"])
    assert "Traceback" not in line


def test_salvage_keeps_the_stretch_before_the_clock_step_with_a_warning(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _write_log(tmp_path / "back.mcap", back_at=500)
    result = runner.invoke(app, ["ingest", "back.mcap", "--out", "ds", "--salvage"])
    assert result.exit_code == 0, result.output
    warnings = [l for l in result.output.splitlines() if "clock step" in l]
    assert len(warnings) == 1 and "goes back 2.990 s at 4.990 s (log time)" in warnings[0]
    ds = load_dataset(tmp_path / "ds", "all")
    prov = ds.provenance
    assert len(prov["episodes"]) == 1
    ep = prov["episodes"][0]
    # the frames before the step only: 0 .. 4.99 s, contact from 2 s, approach 2 s kept
    assert ep["contact_onset_s"] == pytest.approx(2.0, abs=0.011) and ep["length"] <= 500
    assert set(prov["logs"][0]["clock_back"]) == {"/vicdata/odometry", "/vicdata/imu", "/vicdata/wrench",
                                                 "/vicdata/reference"}
    z = ds.numpy("observation.position")[:, 2]
    assert np.all(np.diff(z) > 0)               # the climb is monotonic: nothing folded back in
    assert np.isfinite(ds.numpy("observation.state")).all()


def test_a_sensor_whose_header_clock_resets_is_refused_naming_its_role(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _write_log(tmp_path / "ft.mcap", back_at=400, back_s=1.5, header_only=("wrench",))
    _refused(["ingest", "ft.mcap", "--out", "ds"], tmp_path, "ft.mcap: topics.wrench: /vicdata/wrench: its header "
             "clock goes back 1.490 s at 3.990 s into the log (to 2.500 s)", "time: log", keep=["ft.mcap"])
    (tmp_path / "m.yaml").write_text("time: log\n")              # dated by the recorder, it ingests
    result = runner.invoke(app, ["ingest", "ft.mcap", "--mapping", "m.yaml", "--out", "ds"])
    assert result.exit_code == 0, result.output
    assert load_dataset(tmp_path / "ds", "all").provenance["episodes"][0]["length"] > 600


def test_messages_recorded_a_few_milliseconds_out_of_order_are_not_a_clock_step(tmp_path):
    path = _write_log(tmp_path / "jitter.mcap", n=600, reorder=(100, 300, 450))
    prov = ingest([path], tmp_path / "ds")
    assert "clock_back" not in prov["logs"][0] and len(prov["episodes"]) == 1


# -- 4. plots that degrade gracefully ------------------------------------------------------------

def _texts(path_png, fig_texts):
    assert Path(path_png).stat().st_size > 1000
    return " ".join(fig_texts)


def _scatter_texts(monkeypatch, table, path):
    """Draw the evaluation scatter, capturing the texts of its axes."""
    import matplotlib.axes

    seen = []
    text, annotate = matplotlib.axes.Axes.text, matplotlib.axes.Axes.annotate
    monkeypatch.setattr(matplotlib.axes.Axes, "text", lambda self, x, y, s, *a, **k: seen.append(s) or text(self, x, y, s, *a, **k))
    monkeypatch.setattr(matplotlib.axes.Axes, "annotate", lambda self, s, *a, **k: seen.append(s) or annotate(self, s, *a, **k))
    from vicdata.plotting import plot_eval_scatter

    plot_eval_scatter(table, path)
    return _texts(path, seen)


def _table(n_pol=1, pos=0.01, att=1.0):
    rows = [{"policy": f"p{j}", "surface_family": "flat", "position_rmse_m": pos, "attitude_rmse_deg": att,
             "contact_loss_s": 0.0} for j in range(n_pol)]
    return pd.DataFrame(rows)


def test_the_scatter_of_all_nan_metrics_says_there_is_not_enough_data(tmp_path, monkeypatch):
    text = _scatter_texts(monkeypatch, _table(2, np.nan, np.nan), tmp_path / "s.png")
    assert "not enough data for a scatter" in text


def test_the_scatter_of_zero_errors_falls_back_to_linear_axes_with_a_note(tmp_path, monkeypatch):
    text = _scatter_texts(monkeypatch, _table(1, 0.0, 0.0), tmp_path / "s.png")
    assert "linear x axis: some position errors are <= 0" in text and "linear y axis" in text
    assert "not enough data" not in text


def test_the_scatter_of_one_controller_keeps_its_log_axes(tmp_path, monkeypatch):
    import matplotlib.pyplot as plt

    scales = []
    save = plt.Figure.savefig
    monkeypatch.setattr(plt.Figure, "savefig", lambda self, *a, **k: scales.append(
        (self.axes[0].get_xscale(), self.axes[0].get_yscale())) or save(self, *a, **k))
    text = _scatter_texts(monkeypatch, _table(1, 0.004, 0.7), tmp_path / "s.png")
    assert scales == [("log", "log")] and "not enough" not in text and "linear" not in text


def test_histories_of_a_one_step_episode_and_a_learning_curve_without_finite_loss(tmp_path):
    from vicdata.plotting import plot_eval_histories, plot_learning_curve
    from vicdata.sim.batched import run_batch
    from vicdata.policies.factory import parse_policy
    from vicdata.surfaces import load_surfaces

    cfg = SimConfig().replace(task=dict(duration_s=0.01))
    r = run_batch(load_surfaces("train-flat")[:1], [0], parse_policy("teacher"), cfg)[0]
    assert len(r.steps["time"]) == 1
    plot_eval_histories({"teacher": r.steps}, cfg, tmp_path / "h.png")
    assert (tmp_path / "h.png").stat().st_size > 1000
    plot_learning_curve([{"epoch": 0, "train_loss": np.nan, "val_loss": np.nan}], tmp_path / "c.png")
    plot_learning_curve([{"epoch": 0, "train_loss": 0.0, "val_loss": 0.0},
                         {"epoch": 1, "train_loss": 0.0, "val_loss": 0.1}], tmp_path / "z.png")
    assert (tmp_path / "c.png").stat().st_size > 1000 and (tmp_path / "z.png").stat().st_size > 1000


def test_eval_of_one_short_episode_succeeds_and_leaves_no_partial(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = runner.invoke(app, ["eval", "--policies", "teacher", "--surfaces", "train-flat", "--episodes", "1",
                                 "--duration", "1", "--out", "ev"])
    assert result.exit_code == 0, result.output
    assert sorted(p for p in os.listdir(tmp_path)) == ["ev"]
    for name in ("metrics.csv", "summary.md", "scatter.png", "histories.png"):
        assert (tmp_path / "ev" / name).stat().st_size > 0, name
    table = pd.read_csv(tmp_path / "ev" / "metrics.csv")
    assert len(table) == 1 and table["position_rmse_m"].isna().all() and table["steps"].iloc[0] == 100
    assert validate(tmp_path / "ev" / "rollouts") == []
