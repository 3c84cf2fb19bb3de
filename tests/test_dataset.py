"""LeRobot v3.0 datasets: real-LeRobot loading, determinism, interruption, corruption, loading API."""
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
import torch
from conftest import TINY, data_table
from typer.testing import CliRunner

from vicdata.cli import app
from vicdata.generate import GenerateConfig, GenerateError, generate
from vicdata.data.load import DatasetError, load_dataset
from vicdata.data.validate import validate
from vicdata.errors import VicdataError


def test_real_lerobot_loads_every_frame_exactly(tiny_dataset):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    assert os.environ["HF_HUB_OFFLINE"] == "1"
    ds = LeRobotDataset("local/tiny", root=tiny_dataset)
    table = data_table(tiny_dataset)
    assert len(ds) == table.num_rows == 5 * 500 and ds.num_episodes == 5
    info = json.loads((tiny_dataset / "meta" / "info.json").read_text())
    from vicdata.data.lerobot_v3 import column_matrix
    written = {name: column_matrix(table, name) for name in info["features"]}
    for i in range(len(ds)):
        item = ds[i]
        for name, values in written.items():
            got = item[name].numpy().reshape(-1)
            np.testing.assert_array_equal(got.astype(values.dtype), values[i], err_msg=f"{name} frame {i}")
        assert isinstance(item["task"], str) and item["task"].startswith("slide the tool up the wall (train-flat-")


def test_delta_timestamps_pad_at_episode_boundaries(tiny_dataset):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    ds = LeRobotDataset("local/tiny", root=tiny_dataset, delta_timestamps={"action": [-0.02, 0.0, 0.03]})
    first, last = ds[500], ds[999]                               # episode 1 spans 500..999
    assert first["action_is_pad"].tolist() == [True, False, False]
    assert last["action_is_pad"].tolist() == [False, False, True]
    middle = ds[700]
    assert middle["action_is_pad"].tolist() == [False, False, False]
    table = data_table(tiny_dataset)
    from vicdata.data.lerobot_v3 import column_matrix
    actions = column_matrix(table, "action")
    np.testing.assert_array_equal(middle["action"].numpy(), actions[[698, 700, 703]])
    np.testing.assert_array_equal(first["action"][0].numpy(), actions[500])     # padding repeats the edge


def test_plain_hf_parquet_gives_fixed_length_float32_vectors(tiny_dataset):
    import datasets

    files = [str(p) for p in sorted(tiny_dataset.glob("data/chunk-*/file-*.parquet"))]
    hf = datasets.load_dataset("parquet", data_files=files, split="train")
    feat = hf.features["observation.state"]
    assert feat.length == 6 and feat.feature.dtype == "float32"
    assert hf.features["observation.wrench"].length == 6
    assert pq.ParquetFile(files[0]).metadata.num_row_groups == 5       # one row group per episode


def test_same_seed_same_tables_and_workers_do_not_matter(tiny_dataset, tmp_path):
    generate(GenerateConfig(**{**TINY, "workers": 2, "batch_size": 3}), tmp_path / "w2", progress=False)
    assert data_table(tmp_path / "w2").equals(data_table(tiny_dataset))
    a = json.loads((tiny_dataset / "meta" / "vicdata.json").read_text())
    b = json.loads((tmp_path / "w2" / "meta" / "vicdata.json").read_text())
    assert a == b
    assert (tiny_dataset / "meta" / "stats.json").read_text() == (tmp_path / "w2" / "meta" / "stats.json").read_text()
    generate(GenerateConfig(**{**TINY, "seed": 8}), tmp_path / "s8", progress=False)
    assert not data_table(tmp_path / "s8").equals(data_table(tiny_dataset))


def test_killed_run_is_never_complete_and_resume_completes_it(tiny_dataset, tmp_path):
    """A `generate` killed after two episodes leaves nothing at --out (neither vicdata nor LeRobot
    finds a dataset there), a rerun without --resume refuses, and --resume completes it to the
    same table as an uninterrupted run. Fails if generation writes into --out as it goes, if the
    staging is published before the last episode, or if --resume re-plans other episodes."""
    from huggingface_hub.errors import OfflineModeIsEnabled
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "vicdata.cli", "generate", "--surfaces", "train-flat", "--episodes", "5",
           "--seed", "7", "--duration", "5", "--out", str(out)]
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(cmd + ["--batch-size", "1"], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    staged = tmp_path / ".killed.partial" / "episodes"
    deadline = time.time() + 120
    while time.time() < deadline and len(list(staged.glob("ep-*.parquet"))) < 2:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert 2 <= len(list(staged.glob("ep-*.parquet"))) < 5
    # the partial run is not a dataset, for vicdata nor for LeRobot
    with pytest.raises(DatasetError, match="rerun `vicdata generate` with --resume"):
        load_dataset(out)
    # nothing is published at --out before the run completes (a run that wrote into --out as it
    # went fails the first assertion), so LeRobot finds no local dataset there and turns to the
    # Hub: offline in the tests, the error names the repo it looked for
    assert not out.exists()
    with pytest.raises(OfflineModeIsEnabled, match="datasets/local/killed"):
        LeRobotDataset("local/killed", root=out)
    res = CliRunner().invoke(app, cmd[3:])
    assert res.exit_code == 2 and "pass --resume" in res.output
    res = CliRunner().invoke(app, cmd[3:] + ["--resume"])
    assert res.exit_code == 0, res.output
    assert data_table(out).equals(data_table(tiny_dataset))
    assert not (tmp_path / ".killed.partial").exists()


def test_refuses_a_directory_holding_something_else(tiny_dataset, tmp_path):
    other = tmp_path / "other"
    shutil.copytree(tiny_dataset, other)
    cfg = GenerateConfig(**{**TINY, "seed": 9, "episodes": 3})
    with pytest.raises(GenerateError, match="holds a different vicdata dataset; pass --overwrite"):
        generate(cfg, other, progress=False)
    assert data_table(other).equals(data_table(tiny_dataset))          # untouched
    generate(GenerateConfig(**TINY), other, progress=False)            # same config: nothing to do
    generate(cfg, other, overwrite=True, progress=False)
    assert json.loads((other / "meta" / "info.json").read_text())["total_episodes"] == 3
    junk = tmp_path / "junk"
    junk.mkdir()
    (junk / "notes.txt").write_text("mine")
    for overwrite in (False, True):                                    # a folder vicdata did not write: never
        with pytest.raises(VicdataError, match="holds files vicdata did not write"):
            generate(cfg, junk, overwrite=overwrite, progress=False)
    assert sorted(p.name for p in junk.iterdir()) == ["notes.txt"] and (junk / "notes.txt").read_text() == "mine"


def corrupt(kind, root):
    data = sorted(root.glob("data/chunk-*/file-*.parquet"))[0]
    if kind == "truncated":
        raw = data.read_bytes()
        data.write_bytes(raw[: len(raw) // 2])
        return data, "damaged parquet"
    if kind == "no-episodes":
        shutil.rmtree(root / "meta" / "episodes")
        return root / "meta" / "episodes", "no episodes parquet"
    if kind == "wrong-info":
        info = json.loads((root / "meta" / "info.json").read_text())
        info["total_episodes"] = 9
        (root / "meta" / "info.json").write_text(json.dumps(info))
        return root / "meta" / "info.json", "total_episodes 9 but 5 episodes"
    if kind in ("index-shifted", "timestamps-off"):
        import pyarrow as pa
        table = pq.read_table(data)
        name = "index" if kind == "index-shifted" else "timestamp"
        col = table.column(name).to_numpy()
        new = col + 1 if kind == "index-shifted" else (col * 2).astype(np.float32)
        table = table.set_column(table.schema.get_field_index(name), name, pa.array(new))
        pq.write_table(table, data)
        return data, ("'index' is not the global row position" if kind == "index-shifted"
                      else "timestamps of episode 0 do not equal frame_index / fps")
    if kind == "tasks-no-index":
        tasks = pq.read_table(root / "meta" / "tasks.parquet")
        pq.write_table(tasks.replace_schema_metadata(None).drop_columns(["__index_level_0__"]),
                       root / "meta" / "tasks.parquet")
        return root / "meta" / "tasks.parquet", "no pandas index metadata"
    raise ValueError(kind)


def corrupted_copy(tiny_dataset, tmp_path, kind):
    """A copy of the tiny dataset with one defect; validate must name its file and problem."""
    root = tmp_path / "bad"
    shutil.copytree(tiny_dataset, root)
    path, fragment = corrupt(kind, root)
    problems = validate(root)
    assert any(str(path) in p and fragment in p for p in problems), problems
    return root, path, fragment


@pytest.mark.parametrize("kind", ["truncated", "no-episodes", "wrong-info", "tasks-no-index"])
def test_corrupt_inputs_are_reported_with_their_file(tiny_dataset, tmp_path, kind):
    root, path, _ = corrupted_copy(tiny_dataset, tmp_path, kind)
    with pytest.raises(DatasetError) as err:
        load_dataset(root)
    assert str(path) in str(err.value) and "\n" not in str(err.value)
    for command in (["validate", str(root)], ["info", str(root)]):
        res = CliRunner().invoke(app, command)
        assert res.exit_code in (1, 2) and "Traceback" not in res.output
        assert str(path) in res.output


@pytest.mark.parametrize("kind", ["index-shifted", "timestamps-off"])
def test_silent_lerobot_traps_are_caught_by_validate(tiny_dataset, tmp_path, kind):
    root, _, fragment = corrupted_copy(tiny_dataset, tmp_path, kind)
    res = CliRunner().invoke(app, ["validate", str(root)])
    assert res.exit_code == 1 and fragment in res.output


def test_featurize_recomputes_state_with_another_pipeline(tiny_dataset, tmp_path):
    from vicdata.data.featurize import episode_signals
    from vicdata.features import FeaturePipeline

    res = CliRunner().invoke(app, ["featurize", str(tiny_dataset), "--pipeline", "rich", "--out", str(tmp_path / "rich")])
    assert res.exit_code == 0, res.output
    ds = load_dataset(tmp_path / "rich", "all")
    assert ds.features["observation.state"]["shape"] == [13] and validate(tmp_path / "rich") == []
    pipe = FeaturePipeline.named("rich")
    sl = ds.episode_slices()[2]
    expected = pipe.transform(episode_signals({c: ds.numpy(c)[sl] for c in ds.columns}))
    np.testing.assert_allclose(ds.numpy("observation.state")[sl], expected, rtol=1e-6, atol=1e-6)
    src = load_dataset(tiny_dataset, "all")
    np.testing.assert_array_equal(ds.numpy("action"), src.numpy("action"))
    assert ds.provenance["pipeline"]["name"] == "rich" and ds.provenance["splits"] == src.provenance["splits"]


def test_validate_accepts_the_generated_dataset(tiny_dataset):
    assert validate(tiny_dataset) == []
    res = CliRunner().invoke(app, ["validate", str(tiny_dataset)])
    assert res.exit_code == 0 and "valid LeRobot v3.0 dataset" in res.output
    res = CliRunner().invoke(app, ["info", str(tiny_dataset)])
    assert res.exit_code == 0
    for fragment in ("episodes   5", "frames     2500 (25.0 s at 100 fps)", "train-flat", "observation.state"):
        assert fragment in res.output


def test_splits_slices_dataloader_hf_and_lerobot_handles(tiny_dataset):
    """Splits partition the episodes deterministically, slices cut them, an unknown split gets the
    exact one-line error that lists the known ones, and a DataLoader, `batch`, `hf_dataset` and
    `to_lerobot` see the same frames. Fails if the split permutation, the slice syntax, the
    error text or any of the handles' frame order changes."""
    train = load_dataset(tiny_dataset, "train")
    val, test = load_dataset(tiny_dataset, "validation"), load_dataset(tiny_dataset, "test")
    eps = [set(d.episodes) for d in (train, val, test)]
    assert set.union(*eps) == set(range(5)) and sum(map(len, eps)) == 5 and len(eps[1]) == len(eps[2]) == 1
    assert load_dataset(tiny_dataset, "train").episodes == train.episodes          # deterministic
    assert load_dataset(tiny_dataset, "train[:50%]").episodes == train.episodes[:2]
    assert load_dataset(tiny_dataset, "all[1:3]").episodes == [1, 2]
    with pytest.raises(VicdataError) as err:                    # an unknown split is named, with the known ones
        load_dataset(tiny_dataset, "dev")
    assert str(err.value) == ("split 'dev': expected one of ['test', 'train', 'validation', 'all'], optionally "
                              "sliced like train[:80%] or train[10:20]")
    loader = torch.utils.data.DataLoader(train, batch_size=64, shuffle=True,
                                         generator=torch.Generator().manual_seed(0))
    batch = next(iter(loader))
    assert batch["observation.state"].shape == (64, 6) and batch["observation.state"].dtype == torch.float32
    fast = train.batch(torch.arange(10))
    torch.testing.assert_close(fast["action"], torch.stack([train[i]["action"] for i in range(10)]))
    assert len(train.hf_dataset) == len(train)
    lr = train.to_lerobot()
    assert lr.num_episodes == len(train.episodes)


def test_loads_datasets_written_by_lerobot_itself(tmp_path):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    feats = {"observation.state": {"dtype": "float32", "shape": (3,), "names": None},
             "action": {"dtype": "float32", "shape": (2,), "names": None}}
    lr = LeRobotDataset.create("local/ext", fps=50, features=feats, root=tmp_path / "ext", use_videos=False)
    rng = np.random.default_rng(0)
    frames = []
    for e in range(3):
        for _ in range(20):
            f = {"observation.state": rng.random(3, dtype=np.float32), "action": rng.random(2, dtype=np.float32)}
            frames.append(f)
            lr.add_frame({**f, "task": "push"})
        lr.save_episode()
    lr.finalize()
    assert validate(tmp_path / "ext") == []
    ds = load_dataset(tmp_path / "ext", "all")
    assert len(ds) == 60 and ds.provenance is None
    np.testing.assert_array_equal(ds.numpy("observation.state"), np.stack([f["observation.state"] for f in frames]))


def test_catalogue_names_resolve_and_say_how_to_generate(tmp_path):
    with pytest.raises(DatasetError, match=r"run `vicdata generate --recipe demo-flat`"):
        load_dataset("demo-flat")
    with pytest.raises(DatasetError, match="not a catalogue dataset"):
        load_dataset("no-such-dataset")


def test_generate_rejects_bad_input_before_stepping(tmp_path):
    for args, fragment in [(["--episodes", "0"], "--episodes 0: must be in [1, 1000000]"),
                           (["--surfaces", "nowhere"], "neither a suite"),
                           (["--teacher", "pid"], "policy 'pid'"),
                           (["--pipeline", "paper7"], "neither a named set")]:
        base = {"--surfaces": "train-flat", "--episodes": "2", "--out": str(tmp_path / "x")}
        for k, v in zip(args[::2], args[1::2]):
            base[k] = v
        res = CliRunner().invoke(app, ["generate", *[t for kv in base.items() for t in kv]])
        assert res.exit_code == 2 and fragment in res.output and "Traceback" not in res.output, res.output
        assert not (tmp_path / "x").exists()


def test_full_disk_keeps_the_previous_dataset_and_resume_completes(tiny_dataset, tmp_path, monkeypatch):
    import errno

    import vicdata.generate as gen

    out = tmp_path / "disk"
    shutil.copytree(tiny_dataset, out)
    before = data_table(out)
    real, calls = gen.pq.write_table, []

    def filling_up(*args, **kwargs):
        calls.append(1)
        if len(calls) > 2:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real(*args, **kwargs)

    monkeypatch.setattr(gen.pq, "write_table", filling_up)
    cfg = GenerateConfig(**{**TINY, "seed": 11, "batch_size": 1})
    with pytest.raises(GenerateError, match="writing failed \\(No space left on device\\); finished episodes are kept"):
        generate(cfg, out, overwrite=True, progress=False)
    assert data_table(out).equals(before)                      # the previous complete state
    assert len(list((tmp_path / ".disk.partial" / "episodes").glob("ep-*.parquet"))) == 2
    monkeypatch.setattr(gen.pq, "write_table", real)
    generate(cfg, out, resume=True, overwrite=True, progress=False)
    fresh = tmp_path / "fresh"
    generate(cfg, fresh, progress=False)
    assert data_table(out).equals(data_table(fresh))


def test_columns_are_memory_mapped_and_only_the_ones_asked_for_are_read(tiny_dataset):
    """load_dataset(columns=...) converts just those columns to mapped column files; the frames
    it gives (by index, minibatch, per episode, for a split) are the parquet's exactly."""
    from vicdata.data.load import cache_dir

    table = data_table(tiny_dataset)
    ds = load_dataset(tiny_dataset, "all", columns=["action", "observation.state"])
    assert list((cache_dir()).glob("*/*.npy")) == []            # opening reads nothing
    idx = np.array([0, 7, len(ds) - 1, 3, 7])
    b = ds.batch(idx)
    act = np.stack(table.column("action").to_numpy(zero_copy_only=False))
    np.testing.assert_array_equal(b["action"].numpy(), act[idx])
    assert sorted(p.name for p in cache_dir().glob("*/*.npy")) == ["action.npy", "observation.state.npy"]
    full = ds.numpy("action")
    assert isinstance(full.base, np.memmap) or isinstance(full, np.memmap)   # a view of the file, not a copy
    assert not full.flags.writeable
    with pytest.raises(DatasetError, match="column 'observation.wrench' was not loaded"):
        ds.numpy("observation.wrench")
    train = load_dataset(tiny_dataset, "train", columns=["action", "episode_index"])
    epi = table.column("episode_index").to_numpy()
    keep = np.isin(epi, train.episodes)
    np.testing.assert_array_equal(train.numpy("action"), act[keep])
    np.testing.assert_array_equal(train.numpy("episode_index")[:, 0], epi[keep])
    for e, sl in train.episode_slices().items():
        assert (train.numpy("episode_index")[sl, 0] == e).all()
    assert torch.equal(train[5]["action"], torch.from_numpy(act[keep][5]))


def test_a_dataset_of_an_older_schema_is_named_as_such(tiny_dataset, tmp_path):
    """The same config over a dataset an older vicdata wrote (no schema key in its identity): one
    line saying so and what to do, never silently kept or replaced."""
    from vicdata.generate import older_schema

    old = tmp_path / "old"
    shutil.copytree(tiny_dataset, old)
    prov_path = old / "meta" / "vicdata.json"
    prov = json.loads(prov_path.read_text())
    prov["generate"].pop("schema")
    prov_path.write_text(json.dumps(prov))
    assert older_schema(old, GenerateConfig(**TINY)) and not older_schema(tiny_dataset, GenerateConfig(**TINY))
    with pytest.raises(GenerateError, match="older vicdata wrote it .*schema < 3.*pass --overwrite"):
        generate(GenerateConfig(**TINY), old, progress=False)
    assert not older_schema(old, GenerateConfig(**{**TINY, "seed": 99}))    # another dataset altogether


def test_provenance_survives_lerobots_edit_tools(tmp_path, monkeypatch):
    """lerobot-edit-dataset (delete, split, merge) drops meta/vicdata.json; the per-frame
    vicdata.source column and the local registry still say where every episode came from (and what
    is no longer true is dropped). Fails if the source column is not written per frame, or if the
    recovery maps an edited dataset's episodes to the wrong runs or episodes."""
    from lerobot.datasets.dataset_tools import delete_episodes, merge_datasets, split_dataset
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from vicdata.data.info import describe
    from vicdata.data.provenance import registry_dir

    first, other = tmp_path / "first", tmp_path / "other"
    generate(GenerateConfig(**{**TINY, "episodes": 5}), first, progress=False)      # registered in this home
    generate(GenerateConfig(**{**TINY, "seed": 8, "episodes": 2}), other, progress=False)
    a = json.loads((first / "meta" / "vicdata.json").read_text())
    delete_episodes(LeRobotDataset("local/first", root=first), [1], output_dir=tmp_path / "del",
                    repo_id="local/del")
    assert not (tmp_path / "del" / "meta" / "vicdata.json").exists()
    prov = load_dataset(tmp_path / "del", "all").provenance
    assert prov["recovered"] and [e["source_episode"] for e in prov["episodes"]] == [0, 2, 3, 4]
    assert [e["seed"] for e in prov["episodes"]] == [a["episodes"][i]["seed"] for i in (0, 2, 3, 4)]
    assert [e["surface"] for e in prov["episodes"]] == [a["episodes"][i]["surface"] for i in (0, 2, 3, 4)]
    assert prov["generate"] == a["generate"] and prov["sim"] == a["sim"]        # one configuration: still true
    assert sorted(sum(prov["splits"].values(), [])) == [0, 1, 2, 3]             # drawn again for 4 episodes
    text = describe(tmp_path / "del")
    assert "recovered from the vicdata.source column" in text and "1<-2" in text

    # split: each part keeps its own episodes' sources, renumbered from 0
    parts = split_dataset(LeRobotDataset("local/first", root=first), {"a": [0, 3], "b": [1, 2, 4]},
                          output_dir=tmp_path / "split")
    for name, picked in (("a", [0, 3]), ("b", [1, 2, 4])):
        root = Path(parts[name].root)
        assert not (root / "meta" / "vicdata.json").exists()
        prov = load_dataset(root, "all").provenance
        assert prov["recovered"] and [e["source_episode"] for e in prov["episodes"]] == picked
        assert [e["seed"] for e in prov["episodes"]] == [a["episodes"][i]["seed"] for i in picked]

    merge_datasets([LeRobotDataset("local/first", root=first), LeRobotDataset("local/other", root=other)],
                   output_repo_id="local/merged", output_dir=tmp_path / "merged")
    prov = load_dataset(tmp_path / "merged", "all").provenance
    keys = [e["source_dataset"] for e in prov["episodes"]]
    assert len(set(keys)) == 2 and keys == [keys[0]] * 5 + [keys[-1]] * 2
    assert "generate" not in prov                   # two configurations (seeds 7 and 8): no shared one
    # made on another machine: the registry does not know the runs, the column still names them
    monkeypatch.setenv("VICDATA_HOME", str(tmp_path / "elsewhere"))
    assert not registry_dir().exists()
    prov = load_dataset(tmp_path / "merged", "all").provenance
    assert sorted(prov["missing_sources"]) == sorted(set(keys)) and "seed" not in prov["episodes"][0]
    assert "not on this machine" in describe(tmp_path / "merged")


def test_a_dataset_changed_after_its_cache_was_built_is_read_anew(tiny_dataset, tmp_path):
    """The column cache is keyed by every data file's size and time: rewriting a file (here with
    the actions doubled) gives a new entry, never the stale one."""
    import pyarrow as pa

    root = tmp_path / "d"
    shutil.copytree(tiny_dataset, root)
    before = load_dataset(root, "all").numpy("action").copy()
    path = sorted((root / "data").rglob("*.parquet"))[0]
    table = pq.read_table(path)
    i = table.schema.get_field_index("action")
    doubled = pa.array([[2 * v for v in row] for row in table.column("action").to_pylist()],
                       type=table.schema.field("action").type)
    pq.write_table(table.set_column(i, table.schema.field("action"), doubled), path)
    after = load_dataset(root, "all").numpy("action")
    np.testing.assert_allclose(after[:len(doubled)], 2 * before[:len(doubled)], rtol=1e-6)
