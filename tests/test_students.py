"""Students: BC quality, closed loop, checkpoints, the ridge baseline, DAgger, refusals."""
import dataclasses
import json
import shutil

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
import torch
from safetensors.torch import load_file
from typer.testing import CliRunner

from vicdata.cli import app
from vicdata.config import SimConfig
from vicdata.errors import VicdataError
from vicdata.learn.ppo import PPOConfig
from vicdata.learn.bc import BCConfig, train_bc
from vicdata.learn.data import TrainingDataError
from vicdata.policies.student import ModelError, Student
from vicdata.policies import ConstantPolicy
from vicdata.policies.factory import parse_policy
from vicdata.sim.batched import run_batch
from vicdata.sim.table import step_table
from vicdata.surfaces import load_surfaces


def test_bc_student_clones_the_teacher(bc_student):
    student, out = bc_student
    m = json.loads((out / "metrics.json").read_text())
    print("validation R2:", m["val_r2"], "sliding:", m["val_sliding_r2"], m["val_sliding_mae"])
    # sliding in contact, where the F/T explains the teacher: its friction schedule of k_a is
    # learnt (R2 >= 0.9); its k_l on flat walls is the 1.55 N floor (normalised 0.020) lifted to
    # the 2 N onset floor (0.072) for the first 1.5 s of the slide, a clock no input shows, so
    # R2 says little there (measured 0.29) and the error is what counts: within 0.015 of the
    # range (measured 0.009)
    assert m["val_sliding_r2"]["k_a"] >= 0.9
    assert m["val_sliding_mae"]["k_l"] <= 0.015 and m["val_sliding_mae"]["k_a"] <= 0.05
    # over all observable frames lower: the teacher leaves its free-flight gains 1 cm before
    # the wall, which no deployable input shows (measured 0.74 / 0.74)
    assert 0.5 <= m["val_r2"]["k_l"] < 0.95 and 0.5 <= m["val_r2"]["k_a"]
    assert (out / "learning_curve.png").stat().st_size > 10_000
    assert sorted(p.name for p in out.iterdir()) == [".vicdata-output.json", "config.json", "learning_curve.csv",
                                                    "learning_curve.png", "metrics.json", "model.safetensors"]
    cfg = json.loads((out / "config.json").read_text())
    assert cfg["architecture"]["hidden"] == [32, 32, 32] and cfg["pipeline"]["name"] == "paper6"
    assert len(cfg["normalization"]["mean"]) == 6 and cfg["training"]["seed"] == 0
    assert cfg["dataset"]["provenance"]["generate"]["surfaces"] == "train-flat"


def test_bc_student_in_the_closed_loop_reduces_tilt_on_high_friction(bc_student):
    student, out = bc_student
    cfg = SimConfig()
    surface = load_surfaces("eval-3patch")[0]
    a = surface.arrays()
    high = (a["start"][1] + 0.1, a["end"][1] - 0.03)

    def tilt(policy):
        res = run_batch([surface] * 4, [0, 1, 2, 3], policy, cfg)
        assert not any(r.terminated for r in res)
        tabs = [step_table(r.steps, cfg) for r in res]
        return np.mean([t[(t.s_tip > high[0]) & (t.s_tip < high[1]) & (t.time > 4.5)]["pitch_deg"].abs().mean()
                        for t in tabs])

    learned, mid = tilt(parse_policy(str(out))), tilt(ConstantPolicy(0.5, 0.5))
    print(f"high-friction mean |pitch|: student {learned:.2f} deg, constant mid {mid:.2f} deg "
          f"(ratio {learned / mid:.2f})")
    assert learned <= 0.6 * mid


def test_round_trip_is_identical_and_same_seed_same_weights(bc_dataset, bc_student, tmp_path):
    student, out = bc_student
    again = Student.from_pretrained(out)
    x = np.random.default_rng(0).normal(size=(64, 6)) * 3
    np.testing.assert_array_equal(again.predict(x), student.predict(x))
    again.save_pretrained(tmp_path / "copy")
    np.testing.assert_array_equal(Student.from_pretrained(tmp_path / "copy").predict(x), student.predict(x))
    short = BCConfig(dataset=str(bc_dataset), epochs=5, seed=3)
    a = train_bc(short, tmp_path / "a", progress=False)
    b = train_bc(short, tmp_path / "b", progress=False)
    np.testing.assert_array_equal(a.predict(x), b.predict(x))
    wa, wb = load_file(str(tmp_path / "a" / "model.safetensors")), load_file(str(tmp_path / "b" / "model.safetensors"))
    assert wa.keys() == wb.keys() and all(torch.equal(wa[k], wb[k]) for k in wa)
    c = train_bc(BCConfig(dataset=str(bc_dataset), epochs=5, seed=4), tmp_path / "c", progress=False)
    assert not np.array_equal(c.predict(x), a.predict(x))


def test_broken_model_directories_are_refused_naming_the_file(bc_student, tmp_path):
    _, out = bc_student
    missing = tmp_path / "missing"
    shutil.copytree(out, missing)
    (missing / "model.safetensors").unlink()
    with pytest.raises(ModelError, match=f"{missing / 'model.safetensors'}: missing"):
        Student.from_pretrained(missing)
    wrong = tmp_path / "wrong"
    shutil.copytree(out, wrong)
    cfg = json.loads((wrong / "config.json").read_text())
    cfg["architecture"]["hidden"] = [16, 16, 16]
    (wrong / "config.json").write_text(json.dumps(cfg))
    with pytest.raises(ModelError, match="model.safetensors: weights do not match config.json"):
        Student.from_pretrained(wrong)
    for d, fragment in ((missing, "model.safetensors: missing"), (wrong, "weights do not match")):
        res = CliRunner().invoke(app, ["rollout", "--policy", str(d), "--out", str(tmp_path / "r")])
        assert res.exit_code == 2 and fragment in res.output and len(res.output.strip().splitlines()) == 1


def test_rollout_runs_a_model_directory(bc_student, tmp_path):
    _, out = bc_student
    res = CliRunner().invoke(app, ["rollout", "--policy", str(out), "--surfaces", "eval-3patch", "--out", str(tmp_path)])
    assert res.exit_code == 0, res.output
    assert "bc on eval-3patch: 1500 steps, completed" in res.output


def test_ridge_baseline_is_saved_without_pickle_and_is_worse(bc_dataset, bc_student, tmp_path):
    student, _ = bc_student
    res = CliRunner().invoke(app, ["train-bc", "--dataset", str(bc_dataset), "--model", "sklearn-ridge",
                                   "--out", str(tmp_path / "ridge")])
    assert res.exit_code == 0, res.output
    files = sorted(p.name for p in (tmp_path / "ridge").iterdir())
    assert files == [".vicdata-output.json", "config.json", "metrics.json", "model.safetensors"]
    ridge = Student.from_pretrained(tmp_path / "ridge")
    m_ridge = ridge.config["metrics"]["val_r2"]
    m_mlp = student.config["metrics"]["val_r2"]
    print("val R2 ridge", m_ridge, "mlp", m_mlp)
    # the teacher's k_l is nearly two-level (free flight vs the contact floor), which a linear
    # model fits about as well; its k_a schedule in the friction is not
    assert m_ridge["k_a"] < m_mlp["k_a"] - 0.05
    assert m_ridge["k_l"] + m_ridge["k_a"] < m_mlp["k_l"] + m_mlp["k_a"]
    # a linear model's prediction is exactly its arrays
    w = load_file(str(tmp_path / "ridge" / "model.safetensors"))
    x = np.random.default_rng(1).normal(size=(5, 6)).astype(np.float32)
    lin = ((x - w["mean"].numpy()) / w["std"].numpy()) @ w["weight"].numpy().T + w["bias"].numpy()
    np.testing.assert_allclose(ridge.predict(x), np.clip(lin, 0, 1), rtol=1e-5, atol=1e-6)


def test_dagger_reports_the_action_gap_per_round(bc_dataset, tmp_path, monkeypatch):
    """Each round's ``action_gap`` is the mean |student - teacher| on the frames that round's
    rollouts visited, with the student they were rolled out with (before the round's refit);
    ``frames`` / ``labelled_steps`` are those rollouts' kept frames and labelled steps, and
    ``aggregated`` adds the frames to the dataset's training frames round by round. Fails if the
    gap is measured after the refit or on other frames, or if frames are dropped or counted twice."""
    from vicdata.data.load import load_dataset
    from vicdata.learn import dagger as dagger_module
    from vicdata.learn.data import load_frames

    real, seen = dagger_module.student_rollouts, []

    def watched(student, surfaces, *args, **kwargs):
        visited, labelled = real(student, surfaces, *args, **kwargs)
        seen.append({"gap": float(np.abs(student.predict(visited.x) - visited.y).mean()), "frames": len(visited.y),
                     "labelled": labelled, "episodes": len(surfaces)})
        return visited, labelled

    monkeypatch.setattr(dagger_module, "student_rollouts", watched)
    cfg = BCConfig(dataset=str(bc_dataset), epochs=20, dagger=2, dagger_episodes=2)
    s = train_bc(cfg, tmp_path / "d", progress=False)
    metrics = s.config["metrics"]
    rounds = metrics["dagger"]
    assert [r["round"] for r in rounds] == [1, 2] and len(seen) == 2
    n_steps = SimConfig.from_dict(load_dataset(bc_dataset, "all").provenance["generate"]["sim"]).task.n_steps
    aggregated = len(load_frames(cfg.dataset, s.pipeline, "train", cfg.frames).y)
    for r, w in zip(rounds, seen):
        assert r["action_gap"] == w["gap"] and w["gap"] > 0
        assert r["frames"] == w["frames"] and r["labelled_steps"] == w["labelled"]
        assert 0 < w["frames"] <= w["labelled"] <= w["episodes"] * n_steps and w["episodes"] == cfg.dagger_episodes
        aggregated += w["frames"]
        assert r["aggregated"] == aggregated
    assert metrics["train_frames"] == aggregated
    assert metrics["teacher_labelled_steps"] == len(load_dataset(bc_dataset, "all")) + sum(w["labelled"] for w in seen)


def test_dagger_rolls_the_student_out_as_deployed(bc_student, monkeypatch):
    """DAgger visits the states of the student as it flies: the gains its rollouts execute are
    :meth:`Student.act`'s (through the model's output low-pass), equal step for step to the
    student run on its own; the frames it keeps are the features it read. Fails if the rollouts
    execute the network's raw output (states the deployed student never sees)."""
    from vicdata.learn import dagger as dagger_module
    from vicdata.policies.teacher import HandcraftedTeacher
    from vicdata.sim.batched import run_batch
    from vicdata.surfaces import load_surfaces

    student = Student.from_pretrained(bc_student[1])
    assert student.output_alpha < 1.0                       # the shipped recipe's 2 Hz filter is on
    sim = SimConfig.from_dict({"task": {"duration_s": 6.0}})
    walls, seeds = load_surfaces("train-flat")[:2], [11, 12]
    real, runs = dagger_module.run_batch, []

    def watched(*args, **kwargs):
        runs.append(real(*args, **kwargs))
        return runs[-1]

    monkeypatch.setattr(dagger_module, "run_batch", watched)
    frames, labelled = dagger_module._label_episodes(student, HandcraftedTeacher(), walls, seeds, 0, sim, "all")
    alone = run_batch(walls, seeds, Student.from_pretrained(bc_student[1]), sim)
    for r, a in zip(runs[0], alone):
        np.testing.assert_array_equal(r.steps["action"], a.steps["action"])
        raw = student.predict(r.steps["features"])
        assert np.abs(raw - r.steps["action"]).max() > 1e-3            # the filter did act
    np.testing.assert_array_equal(frames.x, np.concatenate([r.steps["features"] for r in runs[0]]))
    assert labelled == sum(a.length for a in alone)
    # --dagger-rollout raw (the shipped student's recipe): the network's output, unfiltered
    dagger_module._label_episodes(student, HandcraftedTeacher(), walls, seeds, 0, sim, "all", "raw")
    for r in runs[1]:
        np.testing.assert_allclose(r.steps["action"], student.predict(r.steps["features"]), rtol=1e-6, atol=1e-7)
    with pytest.raises(VicdataError, match="--dagger-rollout 'filtered': expected 'deployed' or 'raw'"):
        train_bc(BCConfig(dataset="-", dagger_rollout="filtered"), "unused")


def _without(dataset, tmp_path, field: str):
    """A copy of ``dataset`` whose provenance lacks ``generate.<field>``."""
    copy = tmp_path / "copy"
    shutil.copytree(dataset, copy)
    meta = copy / "meta" / "vicdata.json"
    prov = json.loads(meta.read_text())
    del prov["generate"][field]
    meta.write_text(json.dumps(prov))
    return copy


@pytest.mark.parametrize("field", ["teacher", "surfaces"])
def test_dagger_refuses_a_dataset_that_does_not_name_its_teacher_or_surfaces(tiny_dataset, tmp_path, field):
    """DAgger labels with the dataset's own teacher on its own walls. Breaks if either falls back to
    a default (the handcrafted teacher, train-flat) or the refusal comes after the first fit."""
    copy = _without(tiny_dataset, tmp_path, field)
    with pytest.raises(VicdataError) as err:
        train_bc(BCConfig(dataset=str(copy), epochs=1, dagger=1, dagger_episodes=1), tmp_path / "m", progress=False)
    msg = str(err.value)
    assert "\n" not in msg and str(copy) in msg and f"generate.{field} is missing" in msg
    assert not (tmp_path / "m").exists()                        # refused before any training


def test_dagger_refuses_teachers_and_surfaces_it_cannot_build():
    """One line naming the dataset and the field for every teacher or wall set vicdata cannot
    build (breaks if a bad name reaches the rollouts or is replaced by a default)."""
    from vicdata.learn.dagger import dataset_surfaces, dataset_teacher

    cases = [({}, "generate.teacher is missing"),
             ({"generate": {"teacher": "no/such/model"}}, "generate.teacher 'no/such/model' is not here"),
             ({"generate": {"teacher": "lerobot:ckpt"}}, "generate.teacher 'lerobot:ckpt' is not here"),
             ({"generate": {"teacher": "constant:2"}}, "generate.teacher 'constant:2' cannot be built"),
             ({"generate": {"teacher": "handcrafted", "teacher_params": {"wobble": 1.0}}},
              "generate.teacher_params has 'wobble'")]
    for prov, want in cases:
        with pytest.raises(VicdataError, match="^data/d: meta/vicdata.json " + want) as err:
            dataset_teacher(prov, "data/d")
        assert "\n" not in str(err.value)
    for gen, want in (({}, "generate.surfaces is missing"),
                      ({"surfaces": "no-such-suite"}, "generate.surfaces 'no-such-suite' cannot be loaded")):
        with pytest.raises(VicdataError, match="^data/d: meta/vicdata.json " + want):
            dataset_surfaces({"generate": gen}, "data/d")


def test_dagger_labels_with_the_handcrafted_rule_the_dataset_records():
    """The rule's parameters come from the provenance (a dataset labelled by a re-tuned teacher is
    relabelled by that teacher); without them, the current rule."""
    from vicdata.learn.dagger import dataset_teacher
    from vicdata.policies.teacher import HandcraftedTeacher

    params = json.loads(json.dumps({**HandcraftedTeacher().params(), "slew": 0.05}))
    teacher = dataset_teacher({"generate": {"teacher": "handcrafted", "teacher_params": params}}, "d")
    assert teacher == HandcraftedTeacher(slew=0.05)
    assert dataset_teacher({"generate": {"teacher": "handcrafted"}}, "d") == HandcraftedTeacher()
    assert dataset_teacher({"generate": {"teacher": "constant:0.2,0.4"}}, "d").name == ConstantPolicy(0.2, 0.4).name


def test_datasets_without_the_features_or_with_nan_are_refused(tiny_dataset, tmp_path):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    feats = {"observation.state": {"dtype": "float32", "shape": (3,), "names": None},
             "action": {"dtype": "float32", "shape": (2,), "names": None}}
    lr = LeRobotDataset.create("local/bare", fps=100, features=feats, root=tmp_path / "bare", use_videos=False)
    for _ in range(3):
        for _ in range(10):
            lr.add_frame({"observation.state": np.zeros(3, np.float32), "action": np.zeros(2, np.float32), "task": "x"})
        lr.save_episode()
    lr.finalize()
    with pytest.raises(TrainingDataError, match=r"need \['observation.angular_velocity'.*the dataset has \['observation.state'\]"):
        train_bc(BCConfig(dataset=str(tmp_path / "bare")), tmp_path / "m1", progress=False)
    # NaN in one episode's wrench
    bad = tmp_path / "nan"
    shutil.copytree(tiny_dataset, bad)
    path = sorted(bad.glob("data/chunk-*/file-*.parquet"))[0]
    table = pq.read_table(path)
    wrench = table.column("observation.wrench").combine_chunks()
    values = wrench.values.to_numpy().copy()
    epi = table.column("episode_index").to_numpy()
    rows = np.flatnonzero(epi == 2)[100:103]
    for r in rows:
        values[r * 6] = np.nan
    new = pa.FixedSizeListArray.from_arrays(pa.array(values, pa.float32()), 6)
    pq.write_table(table.set_column(table.schema.get_field_index("observation.wrench"), "observation.wrench", new), path)
    res = CliRunner().invoke(app, ["train-bc", "--dataset", str(bad), "--out", str(tmp_path / "m2")])
    assert res.exit_code == 2 and "NaN or inf in the training data of episode(s) [2]" in res.output
    assert not (tmp_path / "m2").exists()


def test_short_finetune_changes_the_actor_and_logs_every_reward_term(bc_student, tmp_path, capsys):
    import pandas as pd

    from vicdata.learn.finetune import TERMS, FinetuneConfig, finetune

    student, out = bc_student
    cfg = FinetuneConfig(keep_rule="return", policy=str(out), steps=3200, critic_warmup_steps=1500, duration_s=8.0, envs=2, keep_best=False,
                         ppo=PPOConfig(rollout_steps=500, batch_size=100))
    tuned = finetune(cfg, tmp_path / "ft", eval_every=1500, eval_episodes=2, progress=True)
    bar = capsys.readouterr().err.split("\r")
    # a progress bar in environment steps, moved during training, with the last evaluation on it
    assert sum("finetune:" in b for b in bar) >= 4 and "ret=" in bar[-1] and "lost=" in bar[-1]
    before, after = student.module.state_dict(), tuned.module.state_dict()
    changed = [k for k in before if not torch.equal(before[k], after[k])]
    assert any(k.startswith("body.") for k in changed) and "head.weight" in changed
    # the BC input normalisation is kept; the applied gains are two more inputs (mean 0.5, std 0.29)
    assert torch.equal(before["mean"], after["mean"][:6]) and torch.equal(before["std"], after["std"][:6])
    np.testing.assert_allclose(after["mean"][6:], [0.5, 0.5]) and np.testing.assert_allclose(after["std"][6:], 0.29)
    assert tuned.pipeline.names[-2:] == ["applied_k_l", "applied_k_a"] and tuned.config["architecture"]["inputs"] == 8
    episodes = pd.read_csv(tmp_path / "ft" / "episodes.csv")
    assert len(episodes) >= 3 and set(TERMS) | {"reward", "length"} <= set(episodes.columns)
    np.testing.assert_allclose(episodes[list(TERMS)].sum(axis=1), episodes["reward"], rtol=1e-9, atol=1e-9)
    evals = json.loads((tmp_path / "ft" / "metrics.json").read_text())["evaluations"]
    assert [e["phase"] for e in evals][:2] == ["start", "after critic warm-up"]
    assert evals[0]["return"] == evals[1]["return"]          # the warm-up leaves the actor alone
    assert Student.from_pretrained(tmp_path / "ft").config["finetune"]["steps"] == 3200


def test_constrained_finetune_moves_lambda_by_lr_times_each_excess_and_logs_it(bc_student, tmp_path):
    """After each rollout in which episodes finished, λ ← clip(λ + lr (mean episode cost − budget),
    0, cap), the cost being the time off the wall while sliding that the episodes' ``cost`` column
    sums: checked update by update from λ's start; the learning curve carries λ and the training
    episodes' cost; the model card names the budget; the cap holds."""
    import pandas as pd

    from vicdata.learn.finetune import FinetuneConfig, finetune

    student, out = bc_student
    cfg = FinetuneConfig(keep_rule="return", policy=str(out), steps=4000, critic_warmup_steps=500, duration_s=4.0, envs=2, keep_best=False,
                         cost_budget_s=0.1, lagrange_lr=10.0, lagrange_init=5.0, lagrange_cap=1e6,
                         ppo=PPOConfig(rollout_steps=500, batch_size=100))
    finetune(cfg, tmp_path / "ft", eval_every=1000, eval_episodes=2, progress=False)
    log = pd.read_csv(tmp_path / "ft" / "constraint.csv")
    episodes = pd.read_csv(tmp_path / "ft" / "episodes.csv")
    assert len(log) >= 3 and log["episodes"].sum() == len(episodes)        # every finished episode, once
    assert (episodes["cost"] >= 0).all() and (episodes["cost"] <= 0.5 + 1e-9).all()   # at most the 0.5 s slide
    lam = 5.0
    for _, row in log.iterrows():
        lam = min(max(lam + 10.0 * (row["episode_cost"] - 0.1), 0.0), 1e6)
        assert row["lambda"] == pytest.approx(lam, abs=1e-9)
    assert (log["budget"] == 0.1).all() and log["lambda"].iloc[-1] < 5.0       # below the budget it falls
    curve = pd.read_csv(tmp_path / "ft" / "learning_curve.csv")
    assert {"lambda", "episode_cost_s", "episode_return"} <= set(curve.columns)
    assert curve["lambda"].iloc[-1] == pytest.approx(log["lambda"].iloc[-1])
    card = Student.from_pretrained(tmp_path / "ft").config["constraint"]
    assert card["budget_s"] == 0.1 and card["lambda_final"] == pytest.approx(log["lambda"].iloc[-1])
    capped = dataclasses.replace(cfg, cost_budget_s=0.0, lagrange_init=0.0, lagrange_lr=1e6, lagrange_cap=2.0)
    finetune(capped, tmp_path / "capped", eval_every=0, progress=False)
    assert (pd.read_csv(tmp_path / "capped" / "constraint.csv")["lambda"] <= 2.0).all()


def test_tensorboard_logs_the_training_and_the_multiplier_and_a_missing_package_is_one_line(bc_student, tmp_path,
                                                                                          monkeypatch):
    """``--tensorboard DIR``: SB3's event files, with λ and the episode cost under ``constraint/``
    for fine-tuning and SB3's own scalars for the RL teacher; without the package, one line."""
    import sys

    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    from vicdata.extras import MissingExtra
    from vicdata.learn.finetune import FinetuneConfig, finetune
    from vicdata.learn.rl_teacher import TeacherConfig, train_teacher

    student, out = bc_student
    cfg = FinetuneConfig(keep_rule="return", policy=str(out), steps=2000, critic_warmup_steps=500, duration_s=4.0,
                         envs=2, cost_budget_s=0.0, ppo=PPOConfig(rollout_steps=500, batch_size=100))
    finetune(cfg, tmp_path / "ft", eval_every=0, progress=False, tensorboard=tmp_path / "tb")
    runs = sorted((tmp_path / "tb").iterdir())
    assert len(runs) == 1                                          # every learn() call writes one run
    acc = EventAccumulator(str(runs[0]))
    acc.Reload()
    tags = set(acc.Tags()["scalars"])
    assert {"constraint/lambda", "constraint/budget", "constraint/episode_cost", "train/value_loss"} <= tags
    logged = [e.value for e in acc.Scalars("constraint/lambda")]
    assert logged[-1] == pytest.approx(Student.from_pretrained(tmp_path / "ft").config["constraint"]["lambda_final"])
    train_teacher(TeacherConfig(steps=1024, envs=2, duration_s=4.0, ppo=PPOConfig(rollout_steps=512, batch_size=128)),
                  tmp_path / "teacher", progress=False, tensorboard=tmp_path / "tb-teacher")
    acc = EventAccumulator(str(next((tmp_path / "tb-teacher").iterdir())))
    acc.Reload()
    assert "train/value_loss" in acc.Tags()["scalars"]
    monkeypatch.setitem(sys.modules, "tensorboard", None)          # as if not installed
    with pytest.raises(MissingExtra, match=r'--tensorboard needs .tensorboard., which is not installed: pip install "vicdata\[tensorboard\]"'):
        finetune(cfg, tmp_path / "ft2", eval_every=0, progress=False, tensorboard=tmp_path / "tb2")
    assert not (tmp_path / "ft2").exists()


def test_finetune_keeps_the_checkpoint_the_criterion_scores_best(bc_student, tmp_path):
    """Keep-best by the study's criterion: each checkpoint's selection episodes are judged against
    the nine constants flown on the same episodes; the kept one passes the most families and, among
    those, has the largest slack; its verdict is on the card."""
    import pandas as pd

    from vicdata.evaluation.selection import CriterionJudge
    from vicdata.learn.finetune import FinetuneConfig, finetune

    student, out = bc_student
    cfg = FinetuneConfig(policy=str(out), steps=2000, critic_warmup_steps=500, duration_s=6.0, envs=2,
                         select_surfaces="val-flat+val-step+val-rock", ppo=PPOConfig(rollout_steps=500, batch_size=100))
    with pytest.raises(VicdataError, match="judge_factory"):           # the rule needs its judge
        finetune(cfg, tmp_path / "none", eval_every=500, eval_episodes=3, progress=False)
    finetune(cfg, tmp_path / "ft", eval_every=500, eval_episodes=3, progress=False, judge_factory=CriterionJudge.factory())
    curve = pd.read_csv(tmp_path / "ft" / "learning_curve.csv", keep_default_na=False)
    assert curve["families_passed"].between(0, 3).all() and (curve["verdict"] != "").all()
    best = max(zip(curve["families_passed"], curve["slack"], curve["timesteps"]), key=lambda r: (r[0], r[1]))
    kept = Student.from_pretrained(tmp_path / "ft").config["kept_checkpoint"]
    assert (kept["families_passed"], kept["timesteps"]) == (best[0], best[2])
    assert "criterion" in Student.from_pretrained(tmp_path / "ft").config["selection"]
    with pytest.raises(VicdataError, match="headline metrics"):       # suites the criterion cannot judge
        CriterionJudge([], ["custom"], [], None)


def test_finetune_keeps_the_best_evaluated_checkpoint(bc_student, tmp_path):
    from vicdata.learn.finetune import FinetuneConfig, finetune
    from vicdata.learn.ppo import evaluate, evaluation_episodes

    student, out = bc_student
    cfg = FinetuneConfig(keep_rule="return", policy=str(out), steps=3000, critic_warmup_steps=1000, duration_s=8.0, envs=2,
                         ppo=PPOConfig(rollout_steps=500, batch_size=100, learning_rate=1e-3))
    tuned = finetune(cfg, tmp_path / "ft", eval_every=500, eval_episodes=2, progress=False)
    m = json.loads((tmp_path / "ft" / "metrics.json").read_text())
    start = m["evaluations"][0]
    eligible = [e for e in m["evaluations"] if e["contact_loss_s"] <= start["contact_loss_s"] + cfg.contact_margin_s]
    best = max(eligible, key=lambda e: e["return"])     # best return among those that hold contact
    assert m["kept_checkpoint"]["return"] == best["return"] and m["kept_checkpoint"]["timesteps"] == best["timesteps"]
    sim = SimConfig().replace(task=dict(duration_s=8.0))
    surfaces = load_surfaces(cfg.surfaces)
    picks, seeds = evaluation_episodes(surfaces, 2)
    assert picks == [surfaces[0], surfaces[len(surfaces) // 2]]    # spread over the set, not its first walls
    again = evaluate(Student.from_pretrained(tmp_path / "ft"), picks, seeds, sim)
    assert again["return"] == pytest.approx(best["return"], rel=1e-9)
    assert tuned.config["kept_checkpoint"]["timesteps"] == best["timesteps"]
    assert "contact_loss_s there is at most the start's + 0.02 s" in tuned.config["selection"]


def test_finetune_selection_never_trades_contact_for_return(bc_student, tmp_path):
    """A contact margin no checkpoint can meet (-1 s) leaves only the start eligible: the result
    is the parent, and says so."""
    from vicdata.learn.finetune import FinetuneConfig, finetune

    student, out = bc_student
    cfg = FinetuneConfig(keep_rule="return", policy=str(out), steps=2000, critic_warmup_steps=500, duration_s=8.0, envs=2, contact_margin_s=-1.0,
                         ppo=PPOConfig(rollout_steps=500, batch_size=100, learning_rate=1e-3))
    tuned = finetune(cfg, tmp_path / "ft", eval_every=500, eval_episodes=2, progress=False)
    m = json.loads((tmp_path / "ft" / "metrics.json").read_text())
    assert len(m["evaluations"]) >= 4 and m["kept_checkpoint"]["phase"] == "start"
    assert tuned.config["same_weights_as_parent"] is True


def test_finetune_with_privileged_critic_and_annealed_noise(bc_student, tmp_path, monkeypatch):
    """The asymmetric critic reads privileged inputs the saved actor does not have; the action noise
    follows the schedule instead of being learnt."""
    from vicdata.learn import finetune as ft
    from vicdata.learn.ppo import with_gains

    seen = []
    real = ft._annealer

    def spy(cfg, start, total):
        cb = real(cfg, start, total)
        orig = cb._on_rollout_start

        def record():
            orig()
            seen.append((cb.model.num_timesteps, float(cb.model.policy.log_std[0])))
        cb._on_rollout_start = record
        return cb
    monkeypatch.setattr(ft, "_annealer", spy)
    student, out = bc_student
    cfg = ft.FinetuneConfig(keep_rule="return", policy=str(out), steps=2500, critic_warmup_steps=500, duration_s=6.0, envs=2,
                            keep_best=False, critic_privileged=True, log_std_final=-3.0,
                            ppo=PPOConfig(rollout_steps=500, batch_size=100, log_std_init=-1.0))
    tuned = ft.finetune(cfg, tmp_path / "ft", progress=False)
    # before the rollouts at 500, 1000, ..., 2000 steps: -1 + (t - 500) / 2000 * (-2)
    assert [t for t, _ in seen] == [500, 1000, 1500, 2000]
    np.testing.assert_allclose([v for _, v in seen], [-1.0 - 2.0 * (t - 500) / 2000 for t, _ in seen], rtol=1e-6)
    assert tuned.pipeline.names == with_gains(student.pipeline).names         # no privileged input
    assert tuned.config["architecture"]["inputs"] == 8
    assert Student.from_pretrained(tmp_path / "ft").config["finetune"]["critic_privileged"] is True


def test_finetuning_runs_in_the_simulator_of_the_students_data():
    from types import SimpleNamespace

    from vicdata.learn.finetune import FinetuneConfig, training_sim

    data_sim = {"randomisation": {"friction_rel": 0.2}, "task": {"ft_noise": [0.05, 0.004], "duration_s": 12.0}}
    student = SimpleNamespace(config={"dataset": {"provenance": {"generate": {"sim": data_sim}}}})
    sim = training_sim(student, FinetuneConfig(keep_rule="return", policy="x", duration_s=8.0, reward={"attitude": 5.0}))
    assert sim.randomisation.friction_rel == 0.2 and tuple(sim.task.ft_noise) == (0.05, 0.004)
    assert sim.task.duration_s == 8.0 and sim.reward.attitude == 5.0        # fine-tuning's own settings win
    bare = training_sim(SimpleNamespace(config={}), FinetuneConfig(keep_rule="return", policy="x"))
    assert bare.randomisation.friction_rel == 0.0 and bare.task.duration_s == 15.0


def test_l1_loss_clones_the_median_where_inputs_are_ambiguous():
    """Two situations the inputs cannot tell apart (70 % want k_l 0, 30 % want 1): the MSE
    student answers the mean (0.3), the L1 student the median (0)."""
    from vicdata.errors import VicdataError
    from vicdata.learn.fit import fit_mlp
    from vicdata.learn.data import Frames

    rng = np.random.default_rng(0)
    x = rng.uniform(-1, 1, (4000, 2))
    y = np.stack([(rng.uniform(size=4000) < 0.3).astype(float), 0.5 + 0.3 * x[:, 0]], -1)
    train, val = Frames(x[:3000], y[:3000], np.zeros(3000)), Frames(x[3000:], y[3000:], np.zeros(1000))
    probe = torch.as_tensor(x[3000:], dtype=torch.float32)
    out = {}
    for loss in ("mse", "l1", "expectile"):
        model, _ = fit_mlp(train, val, BCConfig(dataset="-", loss=loss, expectile=(0.8, 0.5), epochs=60,
                                                patience=60), progress=False)
        with torch.no_grad():
            out[loss] = model(probe).numpy()
    assert abs(out["mse"][:, 0].mean() - 0.3) < 0.05 and out["l1"][:, 0].mean() < 0.05
    # the 0.8-expectile of Bernoulli(0.3): 0.8 p (1 - e) = 0.2 (1 - p) e  ->  e = 0.24 / 0.38
    assert abs(out["expectile"][:, 0].mean() - 0.24 / 0.38) < 0.05
    for loss in out:                          # the unambiguous gain is learnt either way
        np.testing.assert_allclose(out[loss][:, 1], y[3000:, 1], atol=0.05 if loss != "expectile" else 0.08)
    with pytest.raises(VicdataError, match="--loss 'huber'"):
        train_bc(BCConfig(dataset="-", loss="huber"), "unused")
    with pytest.raises(VicdataError, match="--expectile 1.2,0.5: expected two values in"):
        train_bc(BCConfig(dataset="-", loss="expectile", expectile=(1.2, 0.5)), "unused")


def test_expectile_loss_weights_under_and_over_predictions_by_hand():
    from vicdata.learn.fit import _loss

    err = torch.tensor([[-0.5, 0.2], [0.3, -0.1]])         # prediction - label
    # rows: k_l under (w 1.6), k_a over (w 1.0); k_l over (w 0.4), k_a under (w 1.0)
    want = ((1.6 * 0.25 + 1.0 * 0.04) + (0.4 * 0.09 + 1.0 * 0.01)) / 2
    assert float(_loss(err, "expectile", (0.8, 0.5))) == pytest.approx(want, rel=1e-6)
    assert float(_loss(err, "expectile", (0.5, 0.5))) == pytest.approx(float(_loss(err, "mse")), rel=1e-6)


def test_expectile_flat_sets_tau_per_frame_from_the_wall():
    """--expectile-flat: frames of flat walls get their own tau; by hand on two frames; the flag
    comes from the wall's geometry (friction changes only: flat)."""
    from vicdata.learn.fit import _loss, frame_tau
    from vicdata.learn.data import Frames, is_flat
    from vicdata.surfaces import load_surfaces, parse_surfaces

    frames = Frames(np.zeros((2, 1)), np.zeros((2, 2)), np.zeros(2), flat=np.array([True, False]))
    cfg = BCConfig(dataset="-", loss="expectile", expectile=(0.9, 0.5), expectile_flat=(0.6, 0.5))
    tau = frame_tau(frames, cfg)
    np.testing.assert_allclose(tau.numpy(), [[0.6, 0.5], [0.9, 0.5]], rtol=1e-6)
    err = torch.tensor([[-0.5, 0.0], [-0.5, 0.0]])
    assert float(_loss(err, "expectile", tau)) == pytest.approx((1.2 * 0.25 + 1.8 * 0.25) / 2, rel=1e-6)
    assert frame_tau(frames, BCConfig(dataset="-", expectile=(0.9, 0.5))).numpy()[0, 0] == pytest.approx(0.9)
    assert all(is_flat(s) for s in load_surfaces("train-flat"))
    assert not any(is_flat(s) for s in load_surfaces("train-step") + load_surfaces("train-rock"))
    assert is_flat(parse_surfaces("name: f\npatches:\n- {length: 1, friction: 0.1}\n- {length: 2, friction: 0.6}\n")[0])
    with pytest.raises(VicdataError, match="--expectile-flat 0.5: expected two values"):
        train_bc(BCConfig(dataset="-", loss="expectile", expectile_flat=(0.5,)), "unused")


def test_expectile_rough_sets_tau_on_frames_of_tilted_walls_only():
    """--expectile-rough: frames of walls with tilted patches (rock) get their own tau, flat walls
    keep --expectile-flat and steps (offsets only) --expectile; by hand on three frames; the
    flag comes from the wall's geometry; aggregated frames keep it; a bad tau is named."""
    from vicdata.learn.fit import frame_tau
    from vicdata.learn.data import Frames, is_rough
    from vicdata.surfaces import load_surfaces

    frames = Frames(np.zeros((3, 1)), np.zeros((3, 2)), np.zeros(3), flat=np.array([True, False, False]),
                    rough=np.array([False, False, True]))
    cfg = BCConfig(dataset="-", loss="expectile", expectile=(0.85, 0.5), expectile_flat=(0.5, 0.5),
                   expectile_rough=(0.95, 0.6))
    np.testing.assert_allclose(frame_tau(frames, cfg).numpy(), [[0.5, 0.5], [0.85, 0.5], [0.95, 0.6]], rtol=1e-6)
    both = frames + frames
    assert both.rough.tolist() == [False, False, True] * 2
    assert Frames(np.zeros((2, 1)), np.zeros((2, 2)), np.zeros(2)).rough.tolist() == [False, False]
    assert all(is_rough(s) for s in load_surfaces("train-rock"))
    assert not any(is_rough(s) for s in load_surfaces("train-step") + load_surfaces("train-flat"))
    from types import SimpleNamespace
    from vicdata.learn.data import _wall_kinds
    kinds = _wall_kinds(SimpleNamespace(provenance={"generate": {"surfaces": "train-flat+train-step+train-rock"}}))
    for suite, want in (("train-flat", (True, False)), ("train-step", (False, False)), ("train-rock", (False, True))):
        assert all(kinds[s.name] == want for s in load_surfaces(suite)), suite
    assert _wall_kinds(SimpleNamespace(provenance=None)) == {}
    with pytest.raises(VicdataError, match="--expectile-rough 1.0,0.5: expected two values"):
        train_bc(BCConfig(dataset="-", loss="expectile", expectile_rough=(1.0, 0.5)), "unused")


def test_a_per_kind_option_that_changes_nothing_says_so(bc_dataset, tmp_path):
    """bc_dataset is train-flat only: --expectile-rough (no rock frame) warns that it changes
    nothing, naming the dataset; --expectile-flat (every frame flat) does not warn."""
    import warnings as w
    with pytest.warns(UserWarning, match=r"--expectile-rough: .*bc-flat has no training frame of walls with tilted"):
        train_bc(BCConfig(dataset=str(bc_dataset), loss="expectile", expectile_rough=(0.9, 0.5), epochs=1),
                 tmp_path / "a", progress=False)
    with w.catch_warnings():
        w.simplefilter("error")
        train_bc(BCConfig(dataset=str(bc_dataset), loss="expectile", expectile_flat=(0.6, 0.5), epochs=1),
                 tmp_path / "b", progress=False)


def test_flat_weight_weights_frames_of_flat_walls_in_the_batch_mean():
    """--flat-weight: the batch loss is the weighted mean, by hand on three frames; weight 1 is
    the plain mean (no weights at all, so an unweighted recipe trains as before); a batch of one
    kind of wall is unchanged by the weight; a weight <= 0 is refused."""
    from vicdata.learn.fit import _loss, frame_weight
    from vicdata.learn.data import Frames

    frames = Frames(np.zeros((3, 1)), np.zeros((3, 2)), np.zeros(3), flat=np.array([True, False, False]))
    w = frame_weight(frames, BCConfig(dataset="-", flat_weight=3.0))
    np.testing.assert_allclose(w.numpy(), [3.0, 1.0, 1.0])
    err = torch.tensor([[0.1, 0.0], [0.3, 0.0], [0.0, 0.2]])
    per_frame = [0.01, 0.09, 0.04]
    assert float(_loss(err, "mse", weight=w)) == pytest.approx((3 * 0.01 + 0.09 + 0.04) / 5, rel=1e-6)
    assert frame_weight(frames, BCConfig(dataset="-")) is None
    one_kind = Frames(np.zeros((2, 1)), np.zeros((2, 2)), np.zeros(2), flat=np.array([True, True]))
    assert frame_weight(one_kind, BCConfig(dataset="-", flat_weight=3.0)) is None
    assert float(_loss(err, "mse")) == pytest.approx(sum(per_frame) / 3, rel=1e-6)
    same = torch.tensor([3.0, 3.0, 3.0])
    assert float(_loss(err, "l1", weight=same)) == pytest.approx(float(_loss(err, "l1")), rel=1e-6)
    with pytest.raises(VicdataError, match="--flat-weight 0.0: expected a weight > 0"):
        train_bc(BCConfig(dataset="-", flat_weight=0.0), "unused")


def test_output_filter_is_a_first_order_low_pass_restarted_per_episode(bc_student):
    """``output_filter`` (2 Hz by default, in config.json) smooths the commanded gains:
    y_k = y_{k-1} + alpha (net_k - y_{k-1}), alpha = 1 - exp(-2 pi f / fps), started at the first
    command of each episode; without the key the network's output goes straight out."""
    student, out = bc_student
    cfg = json.loads((out / "config.json").read_text())
    assert cfg["output_filter"] == {"cutoff_hz": 2.0} and cfg["training"]["output_filter_hz"] == 2.0
    s = Student.from_pretrained(out)
    raw = Student(s.module, s.pipeline, {k: v for k, v in s.config.items() if k != "output_filter"})
    assert raw.output_alpha == 1.0 and s.output_alpha == pytest.approx(1 - np.exp(-2 * np.pi * 2.0 / 100))
    nets, filt = [], []

    class Both:                                    # closed loop on the filtered student
        name = "both"

        def act(self, o):
            nets.append(raw.act(o))
            filt.append(s.act(o))
            return filt[-1]
    cfg_sim = SimConfig().replace(task=dict(duration_s=1.0))
    run_batch([load_surfaces("train-flat")[0]] * 2, [0, 1], Both(), cfg_sim)
    a = s.output_alpha
    y = nets[0]
    np.testing.assert_allclose(filt[0], y)
    for k in range(1, len(nets)):
        y = y + a * (nets[k] - y)
        np.testing.assert_allclose(filt[k], y, rtol=1e-12)
    lag = np.abs(np.array(filt) - np.array(nets)).max()
    print(f"largest filtered - raw command in 1 s: {lag:.4f}")
    assert len(nets) == 100 and lag > 1e-4            # it does filter (the recurrence above is exact)
    first = len(nets)
    run_batch([load_surfaces("train-flat")[0]] * 2, [0, 1], Both(), cfg_sim)   # a new episode: restarts
    np.testing.assert_allclose(filt[first], nets[first])


def test_tower_masks_by_hand():
    """Two towers over 3 inputs, widths (4, 2): k_l's units read inputs 0 and 2 only, hidden layers
    are block-diagonal, each output reads its own tower; a width that does not split is refused."""
    from vicdata.policies.student import tower_masks

    first, second, head = tower_masks(3, (4, 2), 2, [[0, 2], [0, 1, 2]])
    np.testing.assert_array_equal(first.numpy(), [[1, 0, 1], [1, 0, 1], [1, 1, 1], [1, 1, 1]])
    np.testing.assert_array_equal(second.numpy(), [[1, 1, 0, 0], [0, 0, 1, 1]])
    np.testing.assert_array_equal(head.numpy(), [[1, 0], [0, 1]])
    with pytest.raises(ModelError, match="must split into 2 towers"):
        tower_masks(3, (5,), 2, [[0], [1]])
    with pytest.raises(ModelError, match=r"towers\[0\]: expected input columns in \[0, 3\)"):
        tower_masks(3, (4,), 2, [[3], [1]])


def test_k_l_tower_never_reads_the_inputs_it_was_not_given(bc_dataset, tmp_path):
    """--k-l-inputs: after training (BC and DAgger's refits) k_l does not move when any other
    feature moves, k_a does; the weights between towers are exactly zero, so the saved model is a
    plain MLP (a round trip and every export run it as it is); unknown names are refused."""
    from vicdata.features.pipeline import FeaturePipeline

    names = FeaturePipeline.named("paper6").names
    keep = ("position_error_slide", "velocity_slide")
    cfg = BCConfig(dataset=str(bc_dataset), epochs=6, hidden=(16, 16, 16), k_l_inputs=keep, seed=0)
    student = train_bc(cfg, tmp_path / "towers", progress=False)
    arch = student.config["architecture"]
    assert arch["towers"] == [[names.index(k) for k in keep], list(range(len(names)))]
    x = np.random.default_rng(0).normal(size=(64, len(names))) * np.asarray(student.module.std) + np.asarray(student.module.mean)
    base = student.predict(x)
    for j, name in enumerate(names):
        moved = x.copy()
        moved[:, j] += 3.0 * float(student.module.std[j])
        d = np.abs(student.predict(moved) - base).max(0)
        if name in keep:
            assert d[0] > 1e-4, name
        else:
            assert d[0] == 0.0, name
    assert sum(np.abs(student.predict(np.where(np.arange(len(names)) == j, x + 3.0, x)) - base).max(0)[1] > 1e-4
               for j in range(len(names))) >= 4         # k_a reads the other features
    first = student.module.body[0].weight.detach().numpy()
    assert np.all(first[:8][:, [j for j in range(len(names)) if names[j] not in keep]] == 0.0)
    assert np.all(student.module.body[2].weight.detach().numpy()[:8, 8:] == 0.0)
    again = Student.from_pretrained(tmp_path / "towers")
    np.testing.assert_array_equal(again.predict(x), base)
    with pytest.raises(VicdataError, match="--k-l-inputs nope: expected names of the feature set's features"):
        train_bc(BCConfig(dataset=str(bc_dataset), k_l_inputs=("nope",)), tmp_path / "bad")
    with pytest.raises(VicdataError, match="must be even"):
        train_bc(BCConfig(dataset=str(bc_dataset), hidden=(15,), k_l_inputs=keep), tmp_path / "bad")


def test_finetuning_a_towered_student_keeps_k_l_off_the_other_inputs(bc_dataset, tmp_path):
    """PPO from a towered BC student: the actor changes, and its k_l still reads only its tower's
    inputs (the applied gains PPO adds are k_a's); the saved model says so."""
    from vicdata.learn.finetune import FinetuneConfig, finetune

    keep = ("position_error_slide", "velocity_slide")
    bc = train_bc(BCConfig(dataset=str(bc_dataset), epochs=4, hidden=(16, 16, 16), k_l_inputs=keep, seed=0),
                  tmp_path / "bc", progress=False)
    cfg = FinetuneConfig(keep_rule="return", policy=str(tmp_path / "bc"), steps=2000, critic_warmup_steps=0, duration_s=8.0, envs=2, keep_best=False,
                         ppo=PPOConfig(rollout_steps=500, batch_size=100))
    tuned = finetune(cfg, tmp_path / "ft", eval_every=10_000, eval_episodes=1, progress=False)
    assert not torch.equal(bc.module.body[0].weight, tuned.module.body[0].weight[:, :len(bc.pipeline.names)])
    names = tuned.pipeline.names
    k_l_cols = [names.index(k) for k in keep]
    assert tuned.config["architecture"]["towers"] == [k_l_cols, list(range(len(names)))]
    x = np.asarray(tuned.module.mean) + np.random.default_rng(1).normal(size=(32, len(names))) * np.asarray(tuned.module.std)
    base = tuned.predict(x)
    for j in range(len(names)):
        moved = x.copy()
        moved[:, j] += 2.0 * float(tuned.module.std[j])
        if j not in k_l_cols:
            assert np.abs(tuned.predict(moved) - base)[:, 0].max() == 0.0, names[j]


def _card_value(text: str):
    """A train-bc option value as config.json stores it: numbers, comma lists, names."""
    def one(v):
        try:
            return int(v)
        except ValueError:
            try:
                return float(v)
            except ValueError:
                return v
    return [one(v) for v in text.split(",")] if "," in text else one(text)


LEGACY = {"dagger_rollout": "raw"}
"""Options config.json did not record before they existed (DAgger flew the raw network
output, as older models were trained: ``--dagger-rollout raw``)."""


def test_committed_model_cards_match_their_configs():
    """Every committed model loads, and its card (YAML front matter) names it, counts its teacher
    labels and gives the train-bc command whose options are the ones config.json recorded."""
    import yaml
    from pathlib import Path
    models = sorted(p for folder in ("models", "research/candidates") for p in Path(folder).iterdir()
                    if (p / "config.json").exists())
    assert {"bc-force-all", "bc-towers-all", "bc-memory-all", "bc-motion-all"} <= {p.name for p in models}
    assert [p.name for p in Path("models").iterdir() if (p / "config.json").exists()] == ["bc-force-all"]
    for d in models:
        Student.from_pretrained(d)
        front = yaml.safe_load((d / "README.md").read_text().split("---")[1])
        cfg, metrics = json.loads((d / "config.json").read_text()), json.loads((d / "metrics.json").read_text())
        assert front["model_name"] == d.name
        assert front["teacher_labelled_steps"] == metrics["teacher_labelled_steps"]
        cmd = front["training_command"].split("train-bc", 1)[1].split()
        opts = dict(zip(cmd[::2], cmd[1::2]))
        assert opts.pop("--out") == str(d), d.name
        for flag, value in opts.items():
            key = flag.removeprefix("--").replace("-", "_")
            recorded = cfg["training"].get(key, LEGACY.get(key))
            assert _card_value(value) == recorded, f"{d.name}: {flag} {value} vs {recorded}"


def test_a_killed_finetune_resumes_to_the_weights_of_an_uninterrupted_run(bc_student, tmp_path, monkeypatch):
    """Killed right after its second checkpoint, a fine-tuning resumed with ``resume=True`` ends
    with exactly the weights, learning curve and episodes of the same run left alone; the
    checkpoint is gone at the end; a resume with other options, or with nothing to resume, is
    refused in one line."""
    import pandas as pd

    from vicdata.learn import finetune as ft

    _, parent = bc_student
    cfg = ft.FinetuneConfig(keep_rule="return", policy=str(parent), steps=2000, critic_warmup_steps=500, duration_s=8.0, envs=2,
                            ppo=PPOConfig(rollout_steps=500, batch_size=100))
    whole = ft.finetune(cfg, tmp_path / "whole", eval_every=500, eval_episodes=1, progress=False)
    assert not (tmp_path / "whole" / ft.RESUME).exists()

    class Killed(Exception):
        pass

    save, calls = ft._save_resume, []

    def save_then_die(out, state):
        save(out, state)
        calls.append(state["done"])
        if len(calls) == 2:                      # after the first fine-tuning chunk (1000 steps)
            raise Killed

    monkeypatch.setattr(ft, "_save_resume", save_then_die)
    with pytest.raises(Killed):
        ft.finetune(cfg, tmp_path / "killed", eval_every=500, eval_episodes=1, progress=False)
    monkeypatch.setattr(ft, "_save_resume", save)
    assert calls == [500, 1000] and (tmp_path / "killed" / ft.RESUME).is_dir()
    with pytest.raises(VicdataError, match=r"was started with seed = 0, this run has 1"):
        ft.finetune(dataclasses.replace(cfg, seed=1), tmp_path / "killed", eval_every=500, eval_episodes=1,
                    progress=False, resume=True)
    resumed = ft.finetune(cfg, tmp_path / "killed", eval_every=500, eval_episodes=1, progress=False, resume=True)
    a, b = whole.module.state_dict(), resumed.module.state_dict()
    assert all(torch.equal(a[k], b[k]) for k in a)
    for name in ("learning_curve.csv", "episodes.csv"):
        pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "whole" / name), pd.read_csv(tmp_path / "killed" / name))
    assert not (tmp_path / "killed" / ft.RESUME).exists()
    with pytest.raises(VicdataError, match="nothing to resume"):
        ft.finetune(cfg, tmp_path / "killed", eval_every=500, eval_episodes=1, progress=False, resume=True)
