"""Hostile documents through the real command line: damaged, non-UTF-8, bare-number, duplicate-key,
alias-bomb and self-contradicting files of every kind a user can touch. Each is refused with exit
2 and ONE line naming the file; nothing is left behind (no ``.NAME.partial``, no ``.NAME.lock``)
and every input is untouched, byte for byte."""
from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from vicdata.cli import app
from vicdata.data.publish import staging_dir

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / "models" / "bc-force-all"
LOG = ROOT / "datasets" / "flights-synthetic" / "flight-00.mcap"
MAPPING = {"topics": {"odometry": "/odom", "wrench": "/ft"}, "ft_tare": "none", "twist_frame": "body",
           "gain_ranges": {"k_l": [20, 150], "k_a": [10, 24]}}
TINY_ARGS = ["--surfaces", "train-flat", "--episodes", "5", "--seed", "7", "--sim", '{"task": {"duration_s": 5.0}}',
             "--batch-size", "2"]
"""``generate`` options of the ``tiny_dataset`` fixture (tests/conftest.py)."""
NOT_UTF8 = b'{"a": "\xff\xfe"}'


def _snapshot(root: Path) -> dict[str, bytes | None]:
    return {str(p.relative_to(root)): (p.read_bytes() if p.is_file() else None) for p in sorted(root.rglob("*"))}


def _refused(args: list[str], cwd: Path, name: str) -> str:
    """Run the command in ``cwd``: exit 2, one line naming ``name``, ``cwd`` exactly as it was."""
    before = _snapshot(cwd)
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and name in lines[0], result.output
    after = _snapshot(cwd)
    assert after == before, sorted(set(after) ^ set(before)) or "an input changed"
    return lines[0]


@pytest.fixture
def ds(tiny_dataset, tmp_path, monkeypatch) -> Path:
    """A copy of the tiny dataset in the test's own directory (the working directory)."""
    monkeypatch.chdir(tmp_path)
    shutil.copytree(tiny_dataset, tmp_path / "ds")
    return tmp_path / "ds"


@pytest.fixture
def model(tmp_path, monkeypatch) -> Path:
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "model"
    shutil.copytree(MODEL, out, ignore=shutil.ignore_patterns("export"))
    return out


def _edit_json(path: Path, change) -> None:
    doc = json.loads(path.read_text())
    change(doc)
    path.write_text(json.dumps(doc))


# -- a dataset's meta/vicdata.json -------------------------------------------------------------
@pytest.mark.parametrize("content, expect", [
    (NOT_UTF8, "not UTF-8 text (byte 0xff at offset 7), expected a dataset provenance"),
    (b'{"splits": {"train": [0, 1]', "not valid JSON: line 1, column 28"),
    (b"3", "expected a mapping (dataset provenance) at the top level, got the number 3"),
    (b'{"splits": {"train": [0]}, "splits": {}}', "not valid JSON: line 1: duplicate key 'splits'"),
    (b'{"splits": {"train": "0:5"}}', "splits.train: expected a list of episode indices"),
])
def test_info_refuses_a_damaged_provenance_naming_it(ds, content, expect):
    (ds / "meta" / "vicdata.json").write_bytes(content)
    line = _refused(["info", str(ds)], ds.parent, expect)
    assert "meta/vicdata.json" in line


def test_info_refuses_provenance_of_another_shape_naming_it(ds):
    _edit_json(ds / "meta" / "vicdata.json", lambda d: d.update(pipeline={"features": 3}))
    _refused(["info", str(ds)], ds.parent, "meta/vicdata.json: not the provenance vicdata writes")


@pytest.mark.parametrize("content", [NOT_UTF8, b"{", b"[1, 2]"])
def test_generate_rerun_on_a_dataset_with_damaged_provenance_names_it(ds, content):
    (ds / "meta" / "vicdata.json").write_bytes(content)
    line = _refused(["generate", *TINY_ARGS, "--out", "ds"], ds.parent, "ds/meta/vicdata.json")
    assert "pass --overwrite" in line


def test_train_bc_on_a_dataset_with_a_non_utf8_provenance_names_it(ds):
    (ds / "meta" / "vicdata.json").write_bytes(NOT_UTF8)
    _refused(["train-bc", "--dataset", "ds", "--out", "m"], ds.parent, "ds/meta/vicdata.json: not UTF-8 text")


def test_resume_with_a_non_utf8_plan_names_it(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    staging = staging_dir(tmp_path / "new")
    (staging / "episodes").mkdir(parents=True)
    (staging / "plan.json").write_bytes(b'{"generate": "\xc3\x28"}')
    _refused(["generate", *TINY_ARGS, "--resume", "--out", "new"], tmp_path,
             "plan.json: not UTF-8 text (byte 0xc3 at offset 14), expected a plan of an interrupted run")


# -- a model's config.json and weights --------------------------------------------------------
@pytest.mark.parametrize("content, expect", [
    (b'{"architecture": "\xff"}', "model/config.json: not UTF-8 text (byte 0xff at offset 18), expected a model config"),
    (b"3", "model/config.json: expected a mapping (model config) at the top level, got the number 3"),
    (b'{"architecture": {}, "architecture": {}, "pipeline": {}}', "model/config.json: not valid JSON: line 1: "
                                                                  "duplicate key 'architecture'"),
])
def test_a_damaged_model_config_is_named(model, content, expect):
    (model / "config.json").write_bytes(content)
    for args in (["rollout", "--policy", "model", "--out", "r"],
                 ["eval", "--policies", "model", "--surfaces", "train-flat", "--episodes", "1", "--out", "e"]):
        _refused(args, model.parent, expect)


def test_an_unknown_architecture_or_feature_names_the_config(model):
    config = model / "config.json"
    _edit_json(config, lambda d: d["architecture"].update(type="transformer"))
    _refused(["rollout", "--policy", "model", "--out", "r"], model.parent,
             "model/config.json: architecture.type: 'transformer': expected one of ['mlp', 'sklearn-ridge']")
    _edit_json(config, lambda d: (d["architecture"].update(type="mlp"),
                                  d["pipeline"]["features"][0].update(source="telepathy")))
    _refused(["rollout", "--policy", "model", "--out", "r"], model.parent,
             "model/config.json: pipeline: features[0].source: 'telepathy' is not a signal (expected one of")


def test_a_config_that_disagrees_with_its_weights_names_both_numbers(model):
    _edit_json(model / "config.json", lambda d: d["architecture"].update(inputs=9))
    _refused(["rollout", "--policy", "model", "--out", "r"], model.parent,
             "model/model.safetensors: weights do not match config.json's architecture "
             "(inputs 9, hidden [32, 32, 32], outputs 2): mean has shape [8], the architecture makes it [9]")
    _edit_json(model / "config.json", lambda d: d["architecture"].update(inputs=8, hidden=[32, 16, 32]))
    _refused(["rollout", "--policy", "model", "--out", "r"], model.parent,
             "model/model.safetensors: weights do not match config.json's architecture "
             "(inputs 8, hidden [32, 16, 32], outputs 2): body.2.weight has shape [32, 32], the architecture "
             "makes it [16, 32]")
    _edit_json(model / "config.json", lambda d: (d["architecture"].update(hidden=[32, 32, 32]),
                                                 d["normalization"]["mean"].pop()))
    _refused(["rollout", "--policy", "model", "--out", "r"], model.parent,
             "model/config.json: normalization.mean: expected a list of 8 numbers (the architecture's inputs), "
             "got 7 values")


# -- an export's policy.json against its ONNX model and C header --------------------------------
def _short_export(tmp_path) -> Path:
    """The shipped export with its last input dropped from policy.json (consistently: n_inputs too)."""
    out = tmp_path / "export"
    shutil.copytree(MODEL / "export", out)

    def drop(doc):
        gone = doc["inputs"].pop()
        doc["n_inputs"] -= gone["size"]
    _edit_json(out / "policy.json", drop)
    return out


def test_replay_of_an_export_whose_policy_json_disagrees_with_its_onnx(ds):
    export = _short_export(ds.parent)
    n = json.loads((export / "policy.json").read_text())["n_inputs"]
    _refused(["replay", str(export), "--dataset", "ds", "--out", "o"], ds.parent,
             f"export/policy.onnx: inputs is 22, but {export / 'policy.json'} says {n}")


def test_replay_of_a_c_export_whose_policy_json_disagrees_with_its_header(ds):
    export = _short_export(ds.parent)
    (export / "policy.onnx").unlink()
    n = json.loads((export / "policy.json").read_text())["n_inputs"]
    _refused(["replay", str(export), "--dataset", "ds", "--out", "o"], ds.parent,
             f"export/vicdata_policy.h: N_INPUTS is 22, but {export / 'policy.json'} says {n}")


# -- documents users write: specs, mappings, overrides, recipes, pipeline specs ----------------
def test_a_surface_spec_with_a_key_twice_is_refused_with_its_line(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "wall.yaml").write_text("name: w\npatches:\n- length: 3.0\n  friction: 0.3\n  friction: 0.9\n")
    _refused(["surfaces", "wall.yaml"], tmp_path,
             "wall.yaml: not valid YAML/JSON: line 5, column 3: duplicate key 'friction' (first on line 4)")


def test_sim_overrides_with_a_key_twice_or_not_utf8_are_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    ev = ["eval", "--policies", "teacher", "--surfaces", "train-flat", "--episodes", "1", "--out", "e"]
    (tmp_path / "sim.json").write_text('{"task": {"duration_s": 5.0,\n "duration_s": 50.0}}')
    _refused([*ev, "--sim", "sim.json"], tmp_path,
             "sim.json: not valid YAML/JSON: line 2, column 2: duplicate key 'duration_s' (first on line 1)")
    _refused([*ev, "--sim", '{"task": {}, "task": {}}'], tmp_path,
             "--sim: inline JSON gives the key 'task' twice")
    (tmp_path / "sim.yaml").write_bytes(b"task: {duration_s: 5.0}  # \xe9t\xe9\n")
    _refused([*ev, "--sim", "sim.yaml"], tmp_path,
             "sim.yaml: not UTF-8 text (byte 0xe9 at offset 27), expected a --sim document")


def test_a_pipeline_spec_with_a_key_twice_is_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "pipe.yaml").write_text("name: p\nname: q\nfeatures: []\n")
    _refused(["generate", "--surfaces", "train-flat", "--episodes", "1", "--pipeline", "pipe.yaml", "--out", "d"],
             tmp_path, "pipe.yaml: not valid YAML/JSON: line 2, column 1: duplicate key 'name'")


def test_a_recipe_with_a_key_twice_is_refused(tmp_path, monkeypatch):
    catalogue = tmp_path / "catalogue"
    (catalogue / "r").mkdir(parents=True)
    (catalogue / "r" / "recipe.yaml").write_text("generate:\n  surfaces: train-flat\n  episodes: 2\n  episodes: 9\n")
    monkeypatch.setenv("VICDATA_CATALOGUE", str(catalogue))
    monkeypatch.chdir(tmp_path)
    _refused(["generate", "--recipe", "r", "--out", "d"], tmp_path,
             "recipe.yaml: not valid YAML/JSON: line 4, column 3: duplicate key 'episodes' (first on line 3)")


def test_a_mapping_with_a_key_twice_is_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    shutil.copy(LOG, tmp_path / "flight.mcap")
    (tmp_path / "rig.yaml").write_text(yaml.safe_dump(MAPPING) + "ft_tare: none\n")
    _refused(["ingest", "flight.mcap", "--mapping", "rig.yaml", "--out", "ds"], tmp_path,
             "rig.yaml: not valid YAML/JSON: line 13, column 1: duplicate key 'ft_tare' (first on line 1)")


def test_an_alias_bomb_in_a_mapping_is_refused_at_once(tmp_path, monkeypatch):
    """A billion laughs under a mapping key: refused while read, in well under a second, no lock left."""
    monkeypatch.chdir(tmp_path)
    shutil.copy(LOG, tmp_path / "flight.mcap")
    bomb = ['lol0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    bomb += [f"lol{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 10)]
    (tmp_path / "rig.yaml").write_text(yaml.safe_dump(MAPPING) + "extra:\n" + "".join(f"  {b}\n" for b in bomb)
                                       + "topics_copy: *a9\n")
    t0 = time.perf_counter()
    _refused(["ingest", "flight.mcap", "--mapping", "rig.yaml", "--out", "ds"], tmp_path,
             "rig.yaml: not valid YAML/JSON: line 18, column 9: aliases expand this node by more than 10000 values")
    assert time.perf_counter() - t0 < 1.0


def test_a_small_alias_still_works(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "wall.yaml").write_text("name: w\npatches:\n- &p {length: 1.5, friction: 0.3}\n- *p\n")
    result = runner.invoke(app, ["surfaces", "wall.yaml"])
    assert result.exit_code == 0 and "w: 2 patches, 3.00 m" in result.output, result.output


# -- options that point into a regular file -----------------------------------------------------
def test_a_dataset_option_naming_a_regular_file_names_it(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "notes.txt").write_text("not a dataset\n")
    line = _refused(["info", "notes.txt"], tmp_path, "notes.txt")
    assert "Errno" not in line
    line = _refused(["train-bc", "--dataset", "notes.txt", "--out", "m"], tmp_path, "notes.txt")
    assert "Errno" not in line


def test_an_out_option_through_a_regular_file_names_the_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "notes.txt").write_text("not a directory\n")
    for args in (["rollout", "--policy", "teacher", "--out", "notes.txt/x"],
                 ["generate", "--surfaces", "train-flat", "--episodes", "1", "--out", "notes.txt/x"]):
        line = _refused(args, tmp_path, "notes.txt")
        assert "Errno" not in line, line
