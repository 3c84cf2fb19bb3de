"""Every config field is one command-line option with the field's default (vicdata.cli.options)."""
from __future__ import annotations

import dataclasses
import importlib

import pytest
import typer.main
from typer.testing import CliRunner

from vicdata.cli import COMMANDS, app
from vicdata.cli.options import from_config, settings_of
from vicdata.config import ConfigError
from vicdata.evaluation.run import EvalConfig
from vicdata.generate import GenerateConfig
from vicdata.learn.bc import BCConfig
from vicdata.learn.finetune import FinetuneConfig
from vicdata.learn.ppo import PPOConfig
from vicdata.learn.rl_teacher import TeacherConfig
from vicdata.rollout import RolloutConfig
from vicdata.study import StudyConfig

runner = CliRunner()

CONFIG_COMMANDS = {"rollout": RolloutConfig, "generate": GenerateConfig, "train-bc": BCConfig,
                   "finetune": FinetuneConfig, "train-teacher": TeacherConfig, "eval": EvalConfig,
                   "study": StudyConfig}


def _generated():
    """(command name, decorated function) of every command built from a config."""
    out = {}
    for module in sorted({m for m, _ in COMMANDS.values()}):
        for info in importlib.import_module(module).app.registered_commands:
            if hasattr(info.callback, "config_class"):
                out[info.name] = info.callback
    return out


def test_the_commands_with_a_config_are_built_from_it():
    generated = _generated()
    assert {name: fn.config_class for name, fn in generated.items()} == CONFIG_COMMANDS


def _fields(cls, prefix=""):
    """Every field of a config, nested configs' fields dotted (``ppo.learning_rate``)."""
    out = []
    for f in dataclasses.fields(cls):
        default = f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default
        if dataclasses.is_dataclass(default):
            out += [(prefix + f.name + "." + n, d) for n, d in
                    ((g.name, getattr(default, g.name)) for g in dataclasses.fields(default))]
        else:
            out.append((prefix + f.name, default))
    return out


@pytest.mark.parametrize("name", sorted(CONFIG_COMMANDS))
def test_every_field_is_one_option_with_its_default_and_help(name):
    fn = _generated()[name]
    params = typer.main.get_command(importlib.import_module(COMMANDS[name][0]).app).commands[name].params
    fields = _fields(fn.config_class)
    assert sorted(fn.settings) == sorted(f for f, _ in fields)
    for field, default in fields:
        setting = fn.settings[field]
        options = [p for p in params if setting.option in p.opts]
        assert len(options) == 1, f"{name}: {setting.option} appears {len(options)} times"
        param = options[0]
        assert param.name == setting.name and param.help, f"{name} {setting.option}: no help"
        if default is dataclasses.MISSING:
            assert param.required or name in ("generate", "eval")          # those two complete from a recipe/--study
        elif setting.kind == "document":
            assert param.default is None                # left out: the field's own default
        else:
            assert setting.parse(param.default) == default, f"{name} {setting.option}: {param.default!r} != {default!r}"


def _captured(monkeypatch, module: str, attr: str, args: list[str]):
    seen = {}

    def fake(config, *a, **k):
        seen["config"] = config
        raise SystemExit(0)
    monkeypatch.setattr(importlib.import_module(module), attr, fake)
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    return seen["config"]


@pytest.mark.parametrize("args, module, attr, expected", [
    (["train-bc", "--dataset", "d", "--out", "o"], "vicdata.cli.train", "run_bc", BCConfig(dataset="d")),
    (["finetune", "--policy", "p", "--out", "o"], "vicdata.cli.train", "run_finetune", FinetuneConfig(policy="p")),
    (["train-teacher", "--out", "o"], "vicdata.cli.train", "run_teacher", TeacherConfig()),
    (["rollout", "--policy", "teacher", "--out", "o"], "vicdata.cli.simulate", "run", RolloutConfig(policy="teacher")),
    (["generate", "--surfaces", "s", "--episodes", "3", "--out", "o"], "vicdata.cli.datasets", "run_generate",
     GenerateConfig(surfaces="s", episodes=3)),
    (["eval", "--policies", "teacher", "--surfaces", "s", "--out", "o"], "vicdata.cli.evaluate", "evaluate",
     EvalConfig(policies=("teacher",), surfaces=("s",))),
    (["study", "--out", "o"], "vicdata.cli.evaluate", "run_study", StudyConfig()),
])
def test_a_command_without_options_builds_the_default_config(monkeypatch, args, module, attr, expected):
    assert _captured(monkeypatch, module, attr, args) == expected


def test_lists_none_and_documents_parse_as_the_field_types(monkeypatch):
    cfg = _captured(monkeypatch, "vicdata.cli.train", "run_bc",
                    ["train-bc", "--dataset", "d", "--out", "o", "--hidden", "16,8", "--expectile-flat", "0.7,0.5",
                     "--k-l-inputs", "a,b", "--seed", "3"])
    assert cfg.hidden == (16, 8) and cfg.expectile_flat == (0.7, 0.5) and cfg.k_l_inputs == ("a", "b") and cfg.seed == 3
    cfg = _captured(monkeypatch, "vicdata.cli.train", "run_finetune",
                    ["finetune", "--policy", "p", "--out", "o", "--contact-margin", "none", "--reward",
                     '{"contact": 3.0}', "--no-keep-best"])
    assert cfg.contact_margin_s is None and cfg.reward == {"contact": 3.0} and cfg.keep_best is False
    cfg = _captured(monkeypatch, "vicdata.cli.train", "run_teacher",
                    ["train-teacher", "--out", "o", "--curriculum", "train-flat;train-flat+train-step",
                     "--learning-rate", "0.001"])
    assert cfg.stages == ("train-flat", "train-flat+train-step")
    assert cfg.ppo == dataclasses.replace(TeacherConfig().ppo, learning_rate=0.001)     # the teacher's own defaults


def test_a_malformed_list_is_one_line_naming_the_option():
    result = runner.invoke(app, ["train-bc", "--dataset", "d", "--out", "o", "--hidden", "32,x"])
    assert result.exit_code == 2
    assert "error: --hidden '32,x': expected a list of integers separated by ','" in result.output


def test_an_option_that_is_also_a_field_is_refused():
    @dataclasses.dataclass(frozen=True)
    class C:
        n: int = 1
        """A number."""

    def body(config, n: int = 2):
        pass
    with pytest.raises(TypeError, match="option 'n' is also a field of C"):
        from_config(C)(body)
    assert [s.option for s in settings_of(C)] == ["--n"]


def test_config_errors_reach_the_user_in_one_line(monkeypatch):
    def refuse(config, *a, **k):
        raise ConfigError("epochs = -2: must be >= 1")
    monkeypatch.setattr(importlib.import_module("vicdata.cli.train"), "run_bc", refuse)
    result = runner.invoke(app, ["train-bc", "--dataset", "d", "--out", "o", "--epochs", "5"])
    assert result.exit_code == 2 and result.output.strip().splitlines()[-1] == "error: epochs = -2: must be >= 1"


@pytest.mark.parametrize("args, build", [
    (["generate", "--surfaces", "train-flat", "--episodes", "0"], lambda: GenerateConfig(surfaces="train-flat", episodes=0)),
    (["train-bc", "--dataset", "d", "--dagger", "-2"], lambda: BCConfig(dataset="d", dagger=-2)),
    (["finetune", "--policy", "p", "--gamma", "1.5"], lambda: PPOConfig(gamma=1.5)),
    (["rollout", "--policy", "teacher", "--seed", "-1"], lambda: RolloutConfig(policy="teacher", seed=-1)),
    (["eval", "--policies", "teacher", "--surfaces", "s", "--episodes", "0"],
     lambda: EvalConfig(policies=("teacher",), surfaces=("s",), episodes=0)),
    (["study", "--dagger", "-1"], lambda: StudyConfig(dagger=-1)),
    (["train-bc", "--dataset", "d", "--lr", "nan"], lambda: BCConfig(dataset="d", lr=float("nan"))),
])
def test_the_command_line_and_the_api_refuse_a_value_with_one_message(tmp_path, args, build):
    with pytest.raises(ConfigError) as api:
        build()
    out = tmp_path / "out"
    result = runner.invoke(app, args + ["--out", str(out)])
    assert result.exit_code == 2, result.output
    assert result.output.strip().splitlines() == [f"error: {api.value}"]
    assert not out.exists()
