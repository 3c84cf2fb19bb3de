"""--executor ray on a local Ray instance: the same bytes as a local run, a killed worker is
retried, a failing unit of work stops the run naming its episodes with the staging kept for
--resume, Ctrl-C cancels what is outstanding."""
import json
import os
import sys
import time

import pytest

from typer.testing import CliRunner

from conftest import TINY, data_table
from vicdata.cli import app
from vicdata.generate import GenerateConfig, GenerateError, generate
from vicdata.executor import Executor, TaskError, run_tasks

pytestmark = pytest.mark.usefixtures("ray_session")


@pytest.fixture(autouse=True, scope="module")
def _tasks_by_value():
    """Ray workers import vicdata by name; the test's own task functions travel by value."""
    import ray.cloudpickle

    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    yield
    ray.cloudpickle.unregister_pickle_by_value(sys.modules[__name__])


def _same_dataset(a, b):
    """Every file of the two datasets, byte for byte (tables, meta/stats.json, meta/vicdata.json...)."""
    files = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(b) for p in b.rglob("*") if p.is_file())
    assert any(f.name == "stats.json" for f in files) and any(f.name == "vicdata.json" for f in files)
    for f in files:
        assert (a / f).read_bytes() == (b / f).read_bytes(), f
    assert data_table(a).equals(data_table(b))


def test_generate_on_ray_writes_the_same_bytes_as_a_serial_run(tiny_dataset, tmp_path):
    generate(GenerateConfig(**{**TINY, "executor": "ray", "workers": 2}), tmp_path / "ray", progress=False)
    _same_dataset(tmp_path / "ray", tiny_dataset)
    prov = json.loads((tmp_path / "ray" / "meta" / "vicdata.json").read_text())
    assert "executor" not in prov["generate"]            # how it ran is not what it is


def _dies_once(marker, real):
    def run(work, indices, nthread):
        if 2 in indices and not os.path.exists(marker):
            open(marker, "w").close()
            os._exit(1)                                   # the worker process dies mid-run
        return real(work, indices, nthread)
    return run


def test_a_killed_ray_worker_is_retried_and_the_dataset_equals_a_clean_run(tiny_dataset, tmp_path, monkeypatch):
    import vicdata.generate as gen

    marker = tmp_path / "killed-once"
    monkeypatch.setattr(gen, "_run_episodes", _dies_once(str(marker), gen._run_episodes))
    generate(GenerateConfig(**{**TINY, "executor": "ray"}), tmp_path / "ray", progress=False)
    assert marker.exists()                                # the kill happened
    _same_dataset(tmp_path / "ray", tiny_dataset)


def _fails_on(episode, real):
    def run(work, indices, nthread):
        if episode in indices:
            raise RuntimeError("the policy crashed")
        return real(work, indices, nthread)
    return run


def test_a_failing_task_stops_the_run_naming_its_episodes_and_resume_completes(tiny_dataset, tmp_path, monkeypatch):
    import vicdata.generate as gen

    real = gen._run_episodes
    monkeypatch.setattr(gen, "_run_episodes", _fails_on(3, real))
    out = tmp_path / "bad"
    with pytest.raises(GenerateError) as err:
        generate(GenerateConfig(**{**TINY, "executor": "ray"}), out, progress=False)
    msg = str(err.value)
    assert "episodes 2-3: RuntimeError: the policy crashed" in msg and "--resume" in msg and "\n" not in msg
    assert not out.exists()                               # nothing that looks like a dataset
    staged = sorted(p.name for p in (tmp_path / ".bad.partial" / "episodes").glob("ep-*.parquet"))
    assert "ep-000003.parquet" not in staged
    monkeypatch.setattr(gen, "_run_episodes", real)
    generate(GenerateConfig(**{**TINY, "executor": "ray"}), out, resume=True, progress=False)
    _same_dataset(out, tiny_dataset)


def _slow(i, folder):
    if i > 0:
        time.sleep(3.0)
    open(os.path.join(folder, f"done-{i}"), "w").close()
    return i


def test_leaving_early_cancels_the_outstanding_ray_tasks(tmp_path):
    tasks = [(i, str(tmp_path)) for i in range(6)]
    with pytest.raises(KeyboardInterrupt):
        for i, _ in run_tasks(_slow, tasks, Executor("ray", 2)):
            raise KeyboardInterrupt               # Ctrl-C while the first result comes in
    time.sleep(5.0)                               # longer than any task would have taken
    assert sorted(p.name for p in tmp_path.iterdir()) == ["done-0"]


def _boom(i):
    if i == 1:
        raise ValueError(f"bad input {i}")
    return i * i


@pytest.mark.parametrize("executor", [Executor("local", 1), Executor("local", 2), Executor("ray", 2)])
def test_every_executor_gives_every_result_and_names_a_failing_task(executor):
    assert sorted(run_tasks(_boom, [(0,), (2,), (3,)], executor)) == [(0, 0), (1, 4), (2, 9)]
    if executor.workers > 1 and executor.kind == "local":
        return                                    # a spawned process cannot import this test module
    with pytest.raises(TaskError, match="^task 1: ValueError: bad input 1$"):
        list(run_tasks(_boom, [(0,), (1,)], executor, describe=lambda t: f"task {t[0]}"))


def test_eval_on_ray_gives_the_same_metrics(tmp_path):
    from vicdata.evaluation.run import EvalConfig, evaluate

    cfg = dict(policies=("models/bc-force-all", "constant:0.5,0.5"), surfaces=("eval-3patch",), episodes=2,
               sim={"task": {"duration_s": 6.0}}, rollouts=False)
    evaluate(EvalConfig(**cfg), tmp_path / "local", progress=False)
    evaluate(EvalConfig(**cfg, executor="ray", workers=2), tmp_path / "ray", progress=False)
    assert (tmp_path / "local" / "metrics.csv").read_text() == (tmp_path / "ray" / "metrics.csv").read_text()


def test_executor_options_are_checked():
    from vicdata.errors import VicdataError

    with pytest.raises(VicdataError, match="--executor 'dask': expected one of local, ray"):
        Executor("dask")
    with pytest.raises(VicdataError, match="--ray-address x:1: needs --executor ray"):
        Executor("local", 1, "x:1")
    with pytest.raises(VicdataError, match="--executor"):
        GenerateConfig(**{**TINY, "executor": "dask"}) and generate(GenerateConfig(**{**TINY, "executor": "dask"}), "/nonexistent")


def test_dagger_rollouts_on_ray_equal_the_local_ones():
    """One DAgger round's rollouts, in one batch here and as two Ray tasks: the same frames, labels
    and episode ids (the student's MLP runs on smaller batches there: equal to float rounding)."""
    import numpy as np

    from vicdata.config import SimConfig
    from vicdata.learn.dagger import student_rollouts
    from vicdata.policies.student import Student
    from vicdata.policies.teacher import HandcraftedTeacher
    from vicdata.surfaces import load_surfaces

    student = Student.from_pretrained("models/bc-force-all")
    walls = load_surfaces("train-flat+train-rock")
    picks, seeds = [walls[0], walls[-1], walls[1], walls[-2]], [1, 2, 3, 4]
    sim = SimConfig().replace(task=dict(duration_s=5.0))
    a, na = student_rollouts(student, picks, seeds, sim, "observable", HandcraftedTeacher())
    b, nb = student_rollouts(student, picks, seeds, sim, "observable", HandcraftedTeacher(), Executor("ray", 2))
    assert na == nb == 4 * 500
    np.testing.assert_array_equal(a.episode, b.episode)
    np.testing.assert_array_equal(a.flat, b.flat)
    np.testing.assert_array_equal(a.rough, b.rough)
    assert a.flat.any() and a.rough.any() and not (a.flat & a.rough).any()      # train-flat and train-rock walls
    assert sorted(set(a.episode)) == [-4, -3, -2, -1]
    np.testing.assert_allclose(a.x, b.x, rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(a.y, b.y, rtol=1e-5, atol=1e-6)


def test_sigint_stops_a_ray_generate_and_resume_completes_it(tmp_path):
    """A real Ctrl-C to ``generate --executor ray``: exit 130 with the --resume hint, its tasks stop
    (no episode is written after), nothing is published, and --resume completes the dataset to
    the bytes of an uninterrupted run."""
    import signal
    import subprocess

    out = tmp_path / "ds"
    args = ["generate", "--surfaces", "train-flat", "--episodes", "12", "--duration", "4", "--batch-size", "1"]
    env = {**os.environ, "HF_HUB_OFFLINE": "1"}
    proc = subprocess.Popen([sys.executable, "-m", "vicdata.cli", *args, "--executor", "ray", "--workers", "2",
                             "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    episodes = tmp_path / ".ds.partial" / "episodes"
    deadline = time.monotonic() + 120
    while not (episodes.exists() and len(list(episodes.glob("ep-*.parquet"))) >= 2):
        assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert f"interrupted: finished episodes are kept; rerun with --resume to complete {out}" in err
    done = sorted(episodes.glob("ep-*.parquet"))
    time.sleep(2.0)
    assert sorted(episodes.glob("ep-*.parquet")) == done and len(done) < 12    # the tasks stopped
    assert not out.exists()
    resumed = CliRunner().invoke(app, [*args, "--out", str(out), "--resume"])
    assert resumed.exit_code == 0, resumed.output
    fresh = CliRunner().invoke(app, [*args, "--out", str(tmp_path / "fresh")])
    assert fresh.exit_code == 0, fresh.output
    for name in ("data/chunk-000/file-000.parquet", "meta/episodes/chunk-000/file-000.parquet", "meta/stats.json"):
        assert (out / name).read_bytes() == (tmp_path / "fresh" / name).read_bytes(), name


@pytest.mark.parametrize("command", [["generate", "--surfaces", "train-flat", "--episodes", "2", "--duration", "3"],
                                     ["eval", "--policies", "teacher", "--surfaces", "heldout-flat", "--episodes", "1"]])
def test_a_local_ray_that_does_not_come_up_is_one_line_and_leaves_nothing(tmp_path, command):
    """A real failure to start: Ray's socket paths under a temporary directory longer than
    AF_UNIX allows (a process of its own: this one's Ray is up)."""
    import subprocess

    long_tmp = tmp_path / ("t" * 110)
    long_tmp.mkdir()
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "RAY_TMPDIR": str(long_tmp)}
    env.pop("RAY_ADDRESS", None)
    out = tmp_path / "out" / "x"
    out.parent.mkdir()
    run = subprocess.run([sys.executable, "-m", "vicdata.cli", *command, "--executor", "ray", "--out", str(out)],
                         capture_output=True, text=True, env=env, timeout=300)
    assert run.returncode == 2, run.stderr
    errors = [line for line in run.stderr.replace("\r", "\n").splitlines() if line.startswith("error:")]
    assert len(errors) == 1 and "Traceback" not in run.stderr, run.stderr
    assert errors[0].startswith("error: --executor ray: could not connect to a local Ray instance (")
    assert errors[0].endswith("or run with --executor local")
    assert sorted(p.name for p in out.parent.iterdir()) == []          # no output, no staging, no lock


def test_study_on_ray_writes_its_report_with_the_evaluations_of_a_local_run(tmp_path, monkeypatch):
    """``vicdata study --executor ray`` end to end on a tiny catalogue (one 6-episode recipe for
    every dataset, one BC epoch, one PPO rollout, one episode per suite): STUDY.md is written, and
    the dataset and an evaluation it ran on Ray equal a local run's."""
    from vicdata.evaluation.run import EvalConfig, evaluate

    catalogue = tmp_path / "catalogue" / "tiny"
    catalogue.mkdir(parents=True)
    (catalogue / "recipe.yaml").write_text("generate:\n  surfaces: train-flat\n  episodes: 6\n  seed: 1\n"
                                           "  teacher: handcrafted\n  pipeline: paper6\n"
                                           "  sim:\n    task:\n      duration_s: 4.0\n")
    monkeypatch.setenv("VICDATA_CATALOGUE", str(catalogue.parent))
    monkeypatch.setenv("VICDATA_HOME", str(tmp_path / "home"))
    out = tmp_path / "study"
    result = CliRunner().invoke(app, ["study", "--executor", "ray", "--workers", "2", "--episodes", "1",
                                      "--ppo-steps", "4096", "--eval-every", "0", "--rl-teacher-steps", "0",
                                      "--all-dataset", "tiny", "--noisy-dataset", "tiny",
                                      "--family-datasets", '{"flat": "tiny"}', "--bc-epochs", "1", "--dagger", "0",
                                      "--lerobot", "", "--out", str(out)])
    assert result.exit_code == 0, result.output
    report = (out / "STUDY.md").read_text()
    assert "## (f) One student on all surface families vs one per family" in report and "heldout-flat" in report
    assert json.loads((out / "study.json").read_text())["executor"] == "ray"
    from vicdata.generate import read_recipe

    generate(read_recipe("tiny"), tmp_path / "local-tiny", progress=False)
    _same_dataset(tmp_path / "home" / "datasets" / "tiny", tmp_path / "local-tiny")
    ray_eval = out / "work" / "eval" / "heldout-flight-like"
    saved = json.loads((ray_eval / "eval.json").read_text())["config"]
    assert saved["executor"] == "ray"
    evaluate(EvalConfig(**{**saved, "executor": "local", "workers": 1,
                           "policies": tuple(saved["policies"]), "surfaces": tuple(saved["surfaces"])}),
             tmp_path / "local-eval", progress=False)
    assert (tmp_path / "local-eval" / "metrics.csv").read_text() == (ray_eval / "metrics.csv").read_text()
