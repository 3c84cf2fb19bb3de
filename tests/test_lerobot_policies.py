"""LeRobot's own policies on vicdata data: a generated dataset carries
observation.environment_state (deployable signals only), `lerobot-train --policy.type=act` trains
on it offline, and `vicdata eval --policies lerobot:<checkpoint>` runs the checkpoint in the loop."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest
from typer.testing import CliRunner

from vicdata.cli import app
from vicdata.generate import GenerateConfig, generate
from vicdata.data.load import load_dataset
from vicdata.data.schema import ENV_STATE
from vicdata.features.contact import contact_frame_wrench, tool_params
from vicdata.config import VehicleConfig

ACT_CPU = ["--policy.type=act", "--policy.device=cpu", "--policy.push_to_hub=false", "--policy.chunk_size=10",
           "--policy.n_action_steps=10", "--policy.dim_model=32", "--policy.n_heads=2",
           "--policy.dim_feedforward=64", "--policy.n_encoder_layers=1", "--policy.n_decoder_layers=1",
           "--policy.use_vae=false"]


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    out = tmp_path_factory.mktemp("lr") / "small"
    generate(GenerateConfig(surfaces="train-flat", episodes=3, seed=2, sim={"task": {"duration_s": 5.0}}), out,
             progress=False)
    return out


def test_environment_state_is_the_contact_frame_wrench_and_the_imu(small):
    ds = load_dataset(small, "all")
    info = json.loads((small / "meta" / "info.json").read_text())
    assert info["features"][ENV_STATE]["shape"] == [12]
    env = ds.numpy(ENV_STATE).astype(np.float64)
    wrench, quat = ds.numpy("observation.wrench"), ds.numpy("observation.quaternion")
    cw = contact_frame_wrench(wrench.astype(np.float64), quat.astype(np.float64), **tool_params(VehicleConfig()))
    np.testing.assert_allclose(env[:, 0], cw["normal"], rtol=1e-4, atol=1e-4)
    np.testing.assert_allclose(env[:, 3:6], cw["moment"], rtol=1e-4, atol=1e-4)
    np.testing.assert_array_equal(env[:, 6:9], ds.numpy("observation.imu_accel"))
    np.testing.assert_array_equal(env[:, 9:12], ds.numpy("observation.imu_gyro"))
    assert env[:, 0].max() > 1.0                            # the tool presses on the wall in these episodes
    # never a privileged signal: the wall's true friction is nowhere in it
    assert not any("friction" == n or n.startswith("privileged") for n in info["features"][ENV_STATE]["names"])


def test_lerobot_trains_act_on_our_data_and_vicdata_evaluates_its_checkpoint(small, tmp_path, monkeypatch):
    out = tmp_path / "act"
    cmd = [sys.executable, "-m", "lerobot.scripts.lerobot_train", "--dataset.repo_id=local/small",
           f"--dataset.root={small}", *ACT_CPU, "--steps=4", "--batch_size=4", "--num_workers=0",
           "--save_freq=4", "--log_freq=2", f"--output_dir={out}", "--wandb.enable=false"]
    res = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "HF_HUB_OFFLINE": "1"}, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    ckpt = out / "checkpoints" / "000004" / "pretrained_model"
    assert (ckpt / "model.safetensors").is_file()
    ev = CliRunner().invoke(app, ["eval", "--policies", f"lerobot:{ckpt}", "--surfaces", "eval-3patch",
                                  "--episodes", "1", "--duration", "5", "--no-rollouts", "--out", str(tmp_path / "ev")])
    assert ev.exit_code == 0, ev.output
    import pandas as pd
    m = pd.read_csv(tmp_path / "ev" / "metrics.csv")
    assert list(m["policy"]) == ["lerobot act (act)"] and m["error"].isna().all() and m["steps"].iloc[0] == 500

    # trained on a slim copy LeRobot's own tool made (meta/vicdata.json gone, vicdata.source kept): the
    # pipeline comes from the recovered provenance (the run is in the registry of the home that made it)
    import shutil

    from lerobot.datasets.dataset_tools import remove_feature
    from lerobot.datasets.lerobot_dataset import LeRobotDataset
    from conftest import SESSION_HOME
    from vicdata.policies.lerobot_policy import LeRobotPolicy

    monkeypatch.setenv("VICDATA_HOME", SESSION_HOME)
    src = LeRobotDataset("local/small", root=small)
    keep = {"observation.state", ENV_STATE, "action", "vicdata.source", "timestamp", "frame_index",
            "episode_index", "index", "task_index"}
    remove_feature(src, [k for k in src.meta.features if k not in keep], output_dir=tmp_path / "slim",
                   repo_id="local/slim")
    assert not (tmp_path / "slim" / "meta" / "vicdata.json").exists()
    moved = tmp_path / "ckpt"
    shutil.copytree(ckpt, moved)
    train = json.loads((moved / "train_config.json").read_text())
    train["dataset"]["root"] = str(tmp_path / "slim")
    (moved / "train_config.json").write_text(json.dumps(train))
    policy = LeRobotPolicy(moved)
    assert policy.pipeline.spec["name"] == "paper6" and len(policy.env_pipeline.names) == 12


def test_a_lerobot_checkpoint_that_is_not_one_is_refused_in_one_line(tmp_path):
    ckpt = tmp_path / "ckpt"
    ckpt.mkdir()
    (ckpt / "config.json").write_text(json.dumps({"type": "act"}))
    res = CliRunner().invoke(app, ["eval", "--policies", f"lerobot:{ckpt}", "--surfaces", "eval-3patch",
                                   "--out", str(tmp_path / "ev")])
    assert res.exit_code == 2 and "train_config.json: missing" in res.output


def test_featurize_gives_a_dataset_without_environment_state_the_same_one(small, tmp_path):
    """An older dataset (the column removed with LeRobot's own tool) gets it back from its raw
    signals, equal to what generate computed online."""
    from lerobot.datasets.dataset_tools import remove_feature
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    remove_feature(LeRobotDataset("local/small", root=small), ENV_STATE, output_dir=tmp_path / "old",
                   repo_id="local/old")
    old = json.loads((tmp_path / "old" / "meta" / "info.json").read_text())
    assert ENV_STATE not in old["features"]
    res = CliRunner().invoke(app, ["featurize", str(tmp_path / "old"), "--pipeline", "paper6", "--out",
                                   str(tmp_path / "new")])
    assert res.exit_code == 0, res.output
    new, src = load_dataset(tmp_path / "new", "all"), load_dataset(small, "all")
    np.testing.assert_allclose(new.numpy(ENV_STATE), src.numpy(ENV_STATE), rtol=1e-5, atol=1e-6)
    np.testing.assert_allclose(new.numpy("observation.state"), src.numpy("observation.state"), rtol=1e-5, atol=1e-6)


def test_a_slim_split_copy_keeps_only_what_policies_read_and_maps_its_episodes_back(small, tmp_path):
    """``featurize --slim --split``: the columns LeRobot policies train on, only the named splits'
    episodes (renumbered, their source index kept), the same values as the full dataset's."""
    src_prov = json.loads((small / "meta" / "vicdata.json").read_text())
    keep = sorted(src_prov["splits"]["train"] + src_prov["splits"]["validation"])
    res = CliRunner().invoke(app, ["featurize", str(small), "--pipeline", "paper6-force", "--slim", "--split",
                                   "train+validation", "--out", str(tmp_path / "slim")])
    assert res.exit_code == 0, res.output
    info = json.loads((tmp_path / "slim" / "meta" / "info.json").read_text())
    assert set(info["features"]) - {"timestamp", "frame_index", "episode_index", "index", "task_index"} == \
        {"observation.state", ENV_STATE, "action", "vicdata.source"}
    assert info["total_episodes"] == len(keep)
    prov = json.loads((tmp_path / "slim" / "meta" / "vicdata.json").read_text())
    assert [e["source_index"] for e in prov["episodes"]] == keep and prov["splits"]["test"] == []
    slim, full = load_dataset(tmp_path / "slim", "all"), load_dataset(small, "all")
    for new, old in enumerate(keep):
        np.testing.assert_array_equal(slim.episode_frames(new)["action"], full.episode_frames(old)["action"])
        np.testing.assert_array_equal(slim.episode_frames(new)["vicdata.source"][:, 1], old)
    # a slim copy has no raw signals left: featurizing it again is refused by name
    res = CliRunner().invoke(app, ["featurize", str(tmp_path / "slim"), "--pipeline", "paper6", "--out",
                                   str(tmp_path / "again")])
    assert res.exit_code != 0 and "lacks" in res.output and not (tmp_path / "again" / "meta").exists()
    res = CliRunner().invoke(app, ["featurize", str(small), "--pipeline", "paper6", "--split", "train+holdout",
                                   "--out", str(tmp_path / "bad")])
    assert res.exit_code != 0 and "no split ['holdout']" in res.output
