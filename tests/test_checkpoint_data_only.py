"""`vicdata finetune --resume` reads a checkpoint of data only: nothing in OUT/.resume/ (or in an
old OUT/.resume.pkl) can name a class or a function that is then built or called. A planted or
damaged checkpoint is one line naming the file (exit 2) and runs nothing; the vector environment
is rebuilt by code and given its saved numbers, stepping on exactly as the one that was saved."""
from __future__ import annotations

import hashlib
import json
import os
import pickle
import pickletools
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import torch
from safetensors.torch import load_file, save_file
from typer.testing import CliRunner

from vicdata.cli import app
from vicdata.config import SimConfig
from vicdata.errors import VicdataError
from vicdata.features.pipeline import FeaturePipeline
from vicdata.learn import finetune as ft
from vicdata.learn import resume_file
from vicdata.learn.feature_vec_env import FeatureVecEnv
from vicdata.learn.ppo import PPOConfig, critic_pipeline, with_gains
from vicdata.sim.vec_env import WallSlideVecEnv
from vicdata.surfaces import load_surfaces

ROOT = Path(__file__).resolve().parents[1]
POLICY = ROOT / "models" / "bc-force-all"
OPTIONS = ["--policy", str(POLICY), "--steps", "1000", "--warmup", "500", "--duration-s", "2", "--envs", "2",
           "--rollout-steps", "500", "--batch-size", "100", "--eval-every", "500", "--eval-episodes", "1",
           "--keep-rule", "return"]
runner = CliRunner()


class Planted:
    """Unpickled, it runs a shell command that leaves ``sentinel``."""

    def __init__(self, sentinel: Path):
        self.sentinel = sentinel

    def __reduce__(self):
        return (os.system, (f"touch {self.sentinel}",))


class PlantedExport:
    """Unpickled, it builds vicdata's exported-policy runner on a folder (which compiles its C)."""

    def __init__(self, folder: Path):
        self.folder = folder

    def __reduce__(self):
        from vicdata.policies.exported import ExportPolicy
        return (ExportPolicy, ("c", str(self.folder)))


def payload_calls(blob: bytes) -> set[str]:
    """The callables a pickle names (read with ``pickletools``: nothing is built or run), among
    ``os.system`` and vicdata's C-compiling export runner."""
    names = {arg for _, arg, _ in pickletools.genops(blob) if isinstance(arg, str)}
    return names & {"system", "ExportPolicy"}


@pytest.fixture(scope="module")
def killed(tmp_path_factory) -> Path:
    """The output of a fine-tuning killed right after its first checkpoint (OPTIONS)."""
    out = tmp_path_factory.mktemp("killed") / "ft"
    cfg = ft.FinetuneConfig(keep_rule="return", policy=str(POLICY), steps=1000, critic_warmup_steps=500, duration_s=2.0, envs=2,
                            ppo=PPOConfig(rollout_steps=500, batch_size=100))

    class Killed(Exception):
        pass

    save = ft._save_resume

    def save_then_die(o, state):
        save(o, state)
        raise Killed

    ft._save_resume = save_then_die
    try:
        with pytest.raises(Killed):
            ft.finetune(cfg, out, eval_every=500, eval_episodes=1, progress=False)
    finally:
        ft._save_resume = save
    assert sorted(p.name for p in (out / ft.RESUME).iterdir()) == sorted(resume_file.FILES)
    return out


@pytest.fixture
def out(killed, tmp_path, monkeypatch) -> Path:
    """A copy of ``killed`` to plant or damage; building vicdata's export runner (which compiles
    and loads an export's C) leaves a sentinel instead."""
    import vicdata.policies.exported as exported

    copy = tmp_path / "ft"
    shutil.copytree(killed, copy)
    monkeypatch.setattr(exported.ExportPolicy, "__init__", lambda self, *a, **k: (tmp_path / "compiled").touch())
    monkeypatch.setattr(exported, "compile_c", lambda *a, **k: (tmp_path / "compiled").touch())
    return copy


def _digest(folder: Path) -> dict:
    return {p.relative_to(folder).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def _refused(out: Path, named: Path) -> str:
    """Resume ``out`` on the command line: exit 2, one line naming ``named``, nothing changed in
    the output, no sentinel anywhere."""
    before = _digest(out)
    result = runner.invoke(app, ["finetune", *OPTIONS, "--out", str(out), "--resume"])
    lines = result.output.strip().splitlines()
    assert result.exit_code == 2, result.output
    assert len(lines) == 1 and lines[0].startswith("error: ") and str(named) in lines[0], result.output
    assert lines[0].endswith("start again without --resume"), lines[0]
    assert _digest(out) == before
    assert not list(out.parent.glob("ran*")) and not (out.parent / "compiled").exists()
    return lines[0]


def test_an_intact_checkpoint_resumes_on_the_command_line(out):
    """The copy the other tests damage resumes as it is (so what refuses them is the damage)."""
    result = runner.invoke(app, ["finetune", *OPTIONS, "--out", str(out), "--resume"])
    assert result.exit_code == 0, result.output
    assert (out / "model.safetensors").is_file() and not (out / ft.RESUME).exists()
    assert json.loads((out / "metrics.json").read_text())["env_steps"] == 1000


@pytest.mark.parametrize("planted", ["command", "export"])
def test_an_old_pickle_checkpoint_is_refused_unopened(out, planted):
    """A ``.resume.pkl`` (the format of earlier versions) that would run a command, or build
    vicdata's C-compiling export runner on a folder it names, is refused by name; nothing runs."""
    shutil.rmtree(out / ft.RESUME)
    folder = out.parent / "planted-export"
    folder.mkdir()
    obj = Planted(out.parent / "ran") if planted == "command" else PlantedExport(folder)
    blob = pickle.dumps({"config": {}, "env": obj})
    (out / ft.LEGACY_RESUME).write_bytes(blob)
    line = _refused(out, out / ft.LEGACY_RESUME)
    assert "earlier vicdata (a pickle)" in line
    # the payload is live (read as a pickle it would call these), and it did not run
    assert payload_calls(blob) == ({"system"} if planted == "command" else {"ExportPolicy"})
    assert not (out.parent / "ran").exists() and not any(folder.iterdir())


def _state(out: Path) -> dict:
    return json.loads((out / ft.RESUME / resume_file.STATE).read_text())


def _put_state(out: Path, state: dict) -> None:
    (out / ft.RESUME / resume_file.STATE).write_text(json.dumps(state))


def _arrays(out: Path) -> dict:
    with np.load(out / ft.RESUME / resume_file.ARRAYS) as z:
        return {k: z[k] for k in z.files}


def _put_arrays(out: Path, arrays: dict, **kw) -> None:
    np.savez(out / ft.RESUME / resume_file.ARRAYS, **arrays, **kw)


def test_json_that_names_classes_and_functions_is_refused(out):
    """Entries of state.json that name a vicdata class (the export runner, on a folder) or a
    builtin are no entries of a checkpoint: refused by name, nothing is built or called."""
    state = _state(out)
    state["env"]["venv"]["venv"]["py/object"] = "vicdata.policies.exported.ExportPolicy"
    state["env"]["venv"]["venv"]["py/state"] = {"kind": "c", "directory": str(out.parent / "planted-export")}
    state["__reduce__"] = ["builtins.eval", f"__import__('os').system('touch {out.parent / 'ran'}')"]
    _put_state(out, state)
    line = _refused(out, out / ft.RESUME / resume_file.STATE)
    assert re.search(r"(env\.venv\.py/object|__reduce__): is not an entry of a resume checkpoint", line), line


def test_an_npz_with_an_object_array_is_refused_unpickled(out):
    """An object array (a pickle inside the .npz) whose loading would run ``os.system`` is refused."""
    arrays = _arrays(out)
    arrays["env/venv/cmd"] = np.array([Planted(out.parent / "ran")], dtype=object)
    _put_arrays(out, arrays)
    line = _refused(out, out / ft.RESUME / resume_file.ARRAYS)
    assert "cannot be read as numpy arrays" in line and "allow_pickle" in line
    import zipfile
    with zipfile.ZipFile(out / ft.RESUME / resume_file.ARRAYS) as z:     # the array's bytes hold a live pickle
        raw = z.read("env/venv/cmd.npy")
    assert payload_calls(raw[raw.index(b"\x80"):]) == {"system"}
    assert not (out.parent / "ran").exists()


@pytest.mark.parametrize("file, expect", [(resume_file.ARRAYS, "cannot be read as numpy arrays"),
                                          (resume_file.STATE, "cannot be read as JSON"),
                                          (resume_file.TENSORS, "cannot be read as safetensors")])
def test_a_pickle_in_place_of_a_checkpoint_file_is_refused_unpickled(out, file, expect):
    (out / ft.RESUME / file).write_bytes(pickle.dumps(PlantedExport(out.parent)))
    assert expect in _refused(out, out / ft.RESUME / file)


def _truncate_tensors(out):
    path = out / ft.RESUME / resume_file.TENSORS
    path.write_bytes(path.read_bytes()[:200])


def _wrong_type(out):
    state = _state(out)
    state["done"] = "500"
    _put_state(out, state)


def _missing_key(out):
    state = _state(out)
    del state["sb3"]["_n_updates"]
    _put_state(out, state)


def _not_json(out):
    (out / ft.RESUME / resume_file.STATE).write_bytes(b"\x80\x04K\x01.")


def _missing_file(out):
    (out / ft.RESUME / resume_file.ARRAYS).unlink()


def _missing_array(out):
    arrays = _arrays(out)
    del arrays["env/venv/cmd"]
    _put_arrays(out, arrays)


def _wrong_dtype(out):
    arrays = _arrays(out)
    arrays["env/venv/venv/batch/steps"] = arrays["env/venv/venv/batch/steps"].astype(np.float64)
    _put_arrays(out, arrays)


def _wrong_shape(out):
    arrays = _arrays(out)
    arrays["env/venv/venv/physics/state"] = arrays["env/venv/venv/physics/state"][:, :-1]
    _put_arrays(out, arrays)


def _out_of_range(out):
    arrays = _arrays(out)
    arrays["env/venv/venv/surface_index"] = np.array([0, 99], dtype=arrays["env/venv/venv/surface_index"].dtype)
    _put_arrays(out, arrays)


def _generator_out_of_range(out):
    state = _state(out)
    state["env"]["venv"]["venv"]["batch"]["noise"][1]["state"] = -1
    _put_state(out, state)


def _numpy_position_out_of_range(out):
    state = _state(out)
    state["rng"]["numpy"]["pos"] = 10**6                    # numpy would read past its state
    _put_state(out, state)


def _not_a_torch_state(out):
    path = out / ft.RESUME / resume_file.TENSORS
    tensors = load_file(str(path))
    tensors["rng/torch"] = torch.full_like(tensors["rng/torch"], 255)
    save_file(tensors, str(path))


def _wrong_tensor(out):
    path = out / ft.RESUME / resume_file.TENSORS
    tensors = load_file(str(path))
    key = next(k for k in tensors if k.startswith("policy/"))
    tensors[key] = tensors[key].double()
    save_file(tensors, str(path))


def _extra_array(out):
    _put_arrays(out, _arrays(out), **{"env/venv/venv/__class__": np.zeros(1)})


@pytest.mark.parametrize("damage, file, expect", [
    (_truncate_tensors, resume_file.TENSORS, "cannot be read as safetensors"),
    (_wrong_type, resume_file.STATE, "done: a string, expected an integer"),
    (_missing_key, resume_file.STATE, "sb3._n_updates: missing"),
    (_not_json, resume_file.STATE, "cannot be read as JSON"),
    (_missing_file, resume_file.ARRAYS, "missing from the resume checkpoint"),
    (_missing_array, resume_file.ARRAYS, "env.venv.cmd: missing"),
    (_wrong_dtype, resume_file.ARRAYS, "env.venv.venv.batch.steps: an array of float64 and shape (2,), expected an array "
                                       "of int64 and shape (2,)"),
    (_wrong_shape, resume_file.ARRAYS, "env.venv.venv.physics.state: an array of float64 and shape (2, 13)"),
    (_out_of_range, resume_file.ARRAYS, "env.venv.venv.surface_index: [0, 99] outside [0, "),
    (_generator_out_of_range, resume_file.STATE, "env.venv.venv.batch.noise[1].state: -1 is outside"),
    (_wrong_tensor, resume_file.TENSORS, "a tensor of float64"),
    (_numpy_position_out_of_range, resume_file.STATE, "rng.numpy.pos: 1000000 outside [0, 624]"),
    (_not_a_torch_state, resume_file.TENSORS, "rng.torch: not a state of torch's generator"),
    (_extra_array, resume_file.ARRAYS, "env.venv.venv.__class__: is not an entry"),
], ids=lambda x: x.__name__.strip("_") if callable(x) else None)
def test_a_damaged_checkpoint_is_one_line_naming_the_file(out, damage, file, expect):
    damage(out)
    line = _refused(out, out / ft.RESUME / file)
    assert expect in line, line


def test_a_write_killed_half_way_leaves_the_previous_checkpoint_whole(tmp_path, monkeypatch):
    """Killed while the new files are written, or between the two renames, the previous checkpoint
    is what is found and read."""
    where = tmp_path / ".resume"
    first = {"done": 1, "a": np.arange(3.0), "t": torch.ones(2), "nested": {"x": [1, 2.5, "s", None]}}
    resume_file.write(where, first)

    def dies(*a, **k):
        raise KeyboardInterrupt

    with monkeypatch.context() as m:
        m.setattr(resume_file, "save_file", dies)          # while writing the files
        with pytest.raises(KeyboardInterrupt):
            resume_file.write(where, {**first, "done": 2})
    back = resume_file.read(resume_file.find(where))
    assert back["done"] == 1 and np.array_equal(back["a"], first["a"]) and torch.equal(back["t"], first["t"])
    assert back["nested"] == first["nested"]

    real, calls = os.replace, []

    def replace_once(src, dst):                              # between the two renames
        calls.append(dst)
        if len(calls) == 2:
            raise KeyboardInterrupt
        real(src, dst)

    with monkeypatch.context() as m:
        m.setattr(resume_file.os, "replace", replace_once)
        with pytest.raises(KeyboardInterrupt):
            resume_file.write(where, {**first, "done": 3})
    assert not where.exists() and resume_file.find(where) == tmp_path / ".resume.old"
    assert resume_file.read(resume_file.find(where))["done"] == 1
    resume_file.write(where, {**first, "done": 4})
    assert resume_file.find(where) == where and resume_file.read(where)["done"] == 4
    assert sorted(p.name for p in tmp_path.iterdir()) == [".resume"]


def test_conform_checks_every_entry_against_the_template(tmp_path):
    template = {"n": 0, "x": 0.0, "a": np.zeros((2, 3)), "log": [], "maybe": resume_file.Maybe(0.0),
                "rows": resume_file.Records({"k": 0, "s": ""}), "flags": resume_file.Scalars((bool,))}
    good = {"n": 3, "x": 1.5, "a": np.ones((2, 3)), "log": [{"r": 1.0, "name": "x"}], "maybe": None,
            "rows": [{"s": "b", "k": 1}], "flags": [True, False]}
    back = resume_file.conform(good, template, tmp_path)
    assert list(back) == list(template) and back["rows"] == [{"k": 1, "s": "b"}]
    for bad, expect in [({**good, "n": True}, "n: a boolean, expected an integer"),
                        ({**good, "x": 1}, "x: an integer, expected a number"),
                        ({**good, "a": np.ones((2, 3), np.float32)}, "a: an array of float32"),
                        ({**good, "log": [{"r": [1]}]}, "log[0].r: a list"),
                        ({**good, "rows": [{"k": 1}]}, "rows[0].s: missing"),
                        ({**good, "flags": [1]}, "flags[0]: an integer, expected one of bool"),
                        ({**good, "maybe": "eval"}, "maybe: a string, expected a number")]:
        with pytest.raises(VicdataError, match=re.escape(expect)):
            resume_file.conform(bad, template, tmp_path)


@pytest.mark.parametrize("actuator", ["delay", "lag"])
def test_a_restored_environment_steps_on_as_the_saved_one(actuator):
    """Mid-episode, after restarts: the state of a feature vector environment, written and read
    back as a checkpoint, given to one built anew by code, steps on exactly as the saved one
    (observations, rewards, restarts, the finished episodes), noise, vibration and F/T drift on."""
    sim = SimConfig().replace(task=dict(duration_s=1.2, hover_s=0.05, approach_s=0.2, press_s=0.1, settle_s=0.1,
                                        slide_ramp_s=0.1, slide_speed=0.6, ft_noise=(0.3, 0.01), imu_noise=(0.05, 0.01),
                                        ft_vibration=0.2, ft_bias_walk=0.05), actuator=dict(model=actuator))
    surfaces = load_surfaces("train-flat+train-step")

    def build():
        venv = WallSlideVecEnv(surfaces, 3, cfg=sim, observation_keys=None, seed=7, info_terms=False)
        return FeatureVecEnv(venv, with_gains(FeaturePipeline.named("paper6-force-lowpass")), output_alpha=0.4,
                             critic_pipeline=critic_pipeline())

    actions = np.random.default_rng(0).uniform(-3, 3, (300, 3, 2))
    a = build()
    a.reset()
    for x in actions[:150]:
        a.step(x)
    assert a.episodes, "no episode has ended before the checkpoint"
    tmp = Path(os.environ.get("TMPDIR", "/tmp")) / f"vicdata-env-state-{os.getpid()}-{actuator}"
    resume_file.write(tmp, {"env": a.state_dict()})
    b = build()
    b.reset()
    state = resume_file.conform(resume_file.read(tmp), {"env": resume_file.template_of(b.state_dict())}, tmp)
    resume_file.remove(tmp)
    b.load_state_dict(state["env"])
    for x in actions[150:]:
        oa, ra, da, ia = a.step(x)
        ob, rb, db, ib = b.step(x)
        assert np.array_equal(oa, ob) and np.array_equal(ra, rb) and np.array_equal(da, db)
        for i in np.flatnonzero(da):
            assert np.array_equal(ia[i]["terminal_observation"], ib[i]["terminal_observation"])
    assert len(a.episodes) > len(state["env"]["episodes"]) and a.episodes == b.episodes
    a.close()
    b.close()


READ_PATHS = [re.compile(p) for p in (r"^\s*(import|from)\s+(c?pickle|dill|cloudpickle|joblib|shelve|marshal)\b",
                                      r"allow_pickle\s*=\s*True", r"\bpickle\.loads?\(", r"read_pickle\(",
                                      r"\bUnpickler\b")]


def test_no_unpickler_anywhere_in_the_package():
    """No module of vicdata imports pickle (or a relative) or unpickles; numpy never loads with
    ``allow_pickle=True``; every ``torch.load`` passes ``weights_only=True``."""
    found = []
    for path in sorted((ROOT / "vicdata").rglob("*.py")):
        text = path.read_text(encoding="utf-8")
        for n, line in enumerate(text.splitlines(), 1):
            if any(p.search(line) for p in READ_PATHS):
                found.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()}")
        for m in re.finditer(r"torch\.load\(", text):
            call = text[m.start():text.find(")", m.end()) + 1]
            if not re.search(r"weights_only\s*=\s*True", call):
                found.append(f"{path.relative_to(ROOT)}: {call}")
    assert not found, found
    # the check itself finds what it looks for
    assert any(p.search("import pickle") for p in READ_PATHS)
    assert any(p.search("np.load(f, allow_pickle=True)") for p in READ_PATHS)
