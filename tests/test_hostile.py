"""A careless or hostile user's outputs: no command deletes or replaces what vicdata did not
write, replaces an output of another kind, replaces anything without --overwrite, or writes
into one of its own inputs. Each refusal is exit 2 and one line naming the path, before any
work, with nothing deleted and nothing left behind (no ``.NAME.partial``, no lock)."""
from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from vicdata import outputs
from vicdata.cli import app
from vicdata.data.home import resolve_model

runner = CliRunner()
REPO = Path(__file__).resolve().parents[1]
FLIGHT = REPO / "datasets" / "flights-synthetic" / "flight-00.mcap"


def snapshot(*roots: Path) -> dict:
    """Every file under ``roots`` (and each root's parent listing) with its bytes' hash."""
    seen = {}
    for root in roots:
        seen[f"ls {root.parent}"] = sorted(os.listdir(root.parent))
        if root.is_file():
            seen[str(root)] = hashlib.sha256(root.read_bytes()).hexdigest()
            continue
        for p in sorted(root.rglob("*")):
            seen[str(p)] = hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "dir"
    return seen


def refused(args: list, expect: str, *watched: Path) -> str:
    """Run ``vicdata ARGS``: exit 2, one line containing ``expect``, ``watched`` unchanged."""
    before = snapshot(*watched)
    result = runner.invoke(app, [str(a) for a in args])
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and expect in lines[0], result.output
    assert snapshot(*watched) == before
    return lines[0]


@pytest.fixture
def thesis(tmp_path) -> Path:
    """A user's folder vicdata never wrote: notes, a sub-folder, and files named like ours."""
    d = tmp_path / "thesis"
    (d / "chapter1").mkdir(parents=True)
    (d / "notes.txt").write_text("three years of work")
    (d / "chapter1" / "draft.tex").write_text("\\section{Intro}")
    for name in ("policy.json", "metadata.yaml", "config.json"):      # look-alikes of vicdata's files
        (d / name).write_text("{}")
    return d


@pytest.fixture(scope="module")
def model(tmp_path_factory) -> Path:
    """A copy of the shipped student (never the repository's own files)."""
    d = tmp_path_factory.mktemp("model") / "bc"
    shutil.copytree(resolve_model("bc-force-all"), d, ignore=shutil.ignore_patterns("export"))
    return d


def writers(data: Path, model: Path, flight: Path) -> dict[str, list]:
    """Every writing command with inputs that are fine, its --out left to the test."""
    return {
        "rollout": ["rollout", "--policy", "teacher", "--surfaces", "eval-3patch"],
        "generate": ["generate", "--surfaces", "train-flat", "--episodes", "2", "--duration", "2"],
        "featurize": ["featurize", data, "--pipeline", "paper6"],
        "ingest": ["ingest", flight],
        "export-mcap": ["export-mcap", data, "--format", "rosbag2"],
        "synth-flights": ["synth-flights", "--count", "1", "--duration", "2"],
        "compare": ["compare", data, data],
        "export-policy": ["export-policy", model, "--format", "c"],
        "replay": ["replay", model, "--dataset", data],
        "train-bc": ["train-bc", "--dataset", data, "--epochs", "1"],
        "finetune": ["finetune", "--policy", model, "--steps", "4096"],
        "train-teacher": ["train-teacher", "--steps", "4096"],
        "eval": ["eval", "--policies", "teacher", "--surfaces", "train-flat", "--episodes", "1"],
    }


COMMANDS = list(writers(Path("d"), Path("m"), Path("f")))


@pytest.fixture
def flight(tmp_path) -> Path:
    path = tmp_path / "logs" / "flight-00.mcap"
    path.parent.mkdir()
    shutil.copy(FLIGHT, path)
    return path


@pytest.mark.parametrize("overwrite", [False, True], ids=["plain", "overwrite"])
@pytest.mark.parametrize("command", COMMANDS)
def test_no_command_writes_into_a_folder_vicdata_did_not_write(command, overwrite, thesis, tiny_dataset, model,
                                                              flight):
    args = writers(tiny_dataset, model, flight)[command] + ["--out", thesis] + (["--overwrite"] if overwrite else [])
    line = refused(args, "holds files vicdata did not write", thesis, tiny_dataset, model, flight)
    assert str(thesis) in line


def test_a_study_does_not_carry_on_in_a_folder_vicdata_did_not_write(thesis):
    refused(["study", "--out", thesis], "holds files vicdata did not write", thesis)


@pytest.mark.parametrize("command", ["rollout", "compare", "replay", "eval", "train-bc"])
def test_an_out_that_is_a_users_file_is_refused(command, tmp_path, tiny_dataset, model, flight):
    mine = tmp_path / "notes.txt"
    mine.write_text("mine")
    args = writers(tiny_dataset, model, flight)[command] + ["--out", mine, "--overwrite"]
    refused(args, "is a file, not a directory vicdata wrote", mine)


def test_export_mcap_never_replaces_a_file_it_did_not_write(tmp_path, tiny_dataset):
    mine = tmp_path / "flight.mcap"
    shutil.copy(FLIGHT, mine)                               # a real MCAP, but a user's recording
    refused(["export-mcap", tiny_dataset, "--out", mine, "--overwrite"], "is a file vicdata did not write", mine)
    ok = runner.invoke(app, ["export-mcap", str(tiny_dataset), "--episodes", "0", "--out", str(tmp_path / "x.mcap")])
    assert ok.exit_code == 0, ok.output
    refused(["export-mcap", tiny_dataset, "--episodes", "0", "--out", tmp_path / "x.mcap"], "pass --overwrite",
            tmp_path / "x.mcap")
    again = runner.invoke(app, ["export-mcap", str(tiny_dataset), "--episodes", "1", "--out", str(tmp_path / "x.mcap"),
                                "--overwrite"])
    assert again.exit_code == 0, again.output


@pytest.mark.parametrize("command, holds", [("train-bc", "dataset"), ("generate", "model"), ("eval", "dataset"),
                                            ("export-policy", "model"), ("rollout", "model")])
def test_overwrite_replaces_only_an_output_of_the_same_kind(command, holds, tmp_path, tiny_dataset, model, flight):
    other = tmp_path / "other"
    shutil.copytree(tiny_dataset if holds == "dataset" else model, other)
    args = writers(tiny_dataset, model, flight)[command] + ["--out", other, "--overwrite"]
    refused(args, f"holds a vicdata {holds}, not a", other)


def test_without_overwrite_nothing_is_replaced_and_with_it_a_users_added_files_stay(tmp_path, model):
    out = tmp_path / "export"
    first = runner.invoke(app, ["export-policy", str(model), "--format", "c", "--out", str(out)])
    assert first.exit_code == 0, first.output
    assert outputs.kind_of(out) == "export"
    (out / "flight-notes.md").write_text("flown on 2026-12-01")          # the user's, beside vicdata's files
    refused(["export-policy", model, "--format", "c", "--out", out], "pass --overwrite to replace it", out)
    again = runner.invoke(app, ["export-policy", str(model), "--format", "onnx", "--out", str(out), "--overwrite"])
    assert again.exit_code == 0, again.output
    names = sorted(p.name for p in out.iterdir())
    assert "policy.onnx" in names and "vicdata_policy.c" not in names     # replaced, not merged
    assert (out / "flight-notes.md").read_text() == "flown on 2026-12-01"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_a_rollout_is_replaced_only_with_overwrite(tmp_path):
    out = tmp_path / "teacher"
    args = ["rollout", "--policy", "constant:0.5,0.5", "--surfaces", "eval-3patch", "--out", str(out)]
    assert runner.invoke(app, args).exit_code == 0
    refused(args, "pass --overwrite", out)
    assert runner.invoke(app, args + ["--overwrite"]).exit_code == 0
    assert outputs.kind_of(out) == "rollout" and (out / "rollout.parquet").is_file()


def test_ingest_never_writes_over_the_recording_it_reads(tmp_path, tiny_dataset):
    bag = tmp_path / "bag"
    assert runner.invoke(app, ["export-mcap", str(tiny_dataset), "--episodes", "0", "--format", "rosbag2",
                               "--out", str(bag)]).exit_code == 0
    line = refused(["ingest", bag, "--out", bag, "--overwrite"], "is the input", bag)
    assert str(bag) in line


def test_an_out_that_contains_an_input_is_refused_before_any_work(tmp_path, flight, monkeypatch):
    monkeypatch.chdir(tmp_path)
    refused(["ingest", "logs/flight-00.mcap", "--out", "logs", "--overwrite"], "contains the input", flight.parent)


@pytest.mark.parametrize("command, inside", [("featurize", "data"), ("replay", "data"), ("export-mcap", "data"),
                                             ("train-bc", "data"), ("eval", "model"), ("export-policy", "model"),
                                             ("finetune", "model")])
def test_an_out_inside_or_equal_to_an_input_is_refused(command, inside, tmp_path, tiny_dataset, model, flight):
    data, src = tmp_path / "ds", tmp_path / "src-model"
    shutil.copytree(tiny_dataset, data)
    shutil.copytree(model, src)
    args = writers(data, src, flight)[command]
    if command == "eval":
        args = ["eval", "--policies", src, "--surfaces", "train-flat", "--episodes", "1"]
    root = data if inside == "data" else src
    inner = root / ("x.mcap" if command == "export-mcap" else "sub")
    for out, how in ((root, "is the input"), (inner, "lies inside the input")):
        refused(args + ["--out", out, "--overwrite"], how, root)


def test_generate_into_a_busy_working_directory_runs_no_episode(tmp_path, monkeypatch):
    """``--out .`` in a folder of the user's: refused before the first episode, no ``..partial``."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "paper.tex").write_text("x")
    refused(["generate", "--surfaces", "train-flat", "--episodes", "2", "--out", ".", "--overwrite"],
            "is the working directory", tmp_path)
    assert sorted(os.listdir(tmp_path)) == ["paper.tex"]


def test_an_out_that_is_the_working_directory_is_refused_even_empty(tmp_path, monkeypatch):
    """Publishing moves a directory into place whole, which would pull the folder a user's shell
    stands in from under it: ``--out .`` (or a parent of it) is refused, ``--out ./data`` works."""
    here = tmp_path / "here"
    here.mkdir()
    monkeypatch.chdir(here)
    base = ["generate", "--surfaces", "train-flat", "--episodes", "1", "--duration", "1"]
    refused(base + ["--out", "."], "is the working directory", here)
    refused(base + ["--out", ".."], "contains the working directory", here)
    res = runner.invoke(app, base + ["--out", "data"])
    assert res.exit_code == 0, res.output
    assert outputs.kind_of(here / "data") == "dataset" and sorted(os.listdir(here)) == ["data"]


def test_the_committed_outputs_carry_their_markers():
    """The outputs shipped in the repository are vicdata's (their cards are the user's files)."""
    assert outputs.kind_of(REPO / "models" / "bc-force-all") == "model"
    assert outputs.kind_of(REPO / "models" / "bc-force-all" / "export") == "export"
    assert outputs.kind_of(REPO / "datasets" / "flights-synthetic") == "flight logs"
    assert outputs.kind_of(REPO / "eval" / "report-bc-force-all") == "evaluation"
    assert outputs.user_files(REPO / "models" / "bc-force-all") == ["README.md", "export"]
    assert outputs.user_files(REPO / "datasets" / "flights-synthetic") == ["README.md"]


def test_replacing_deletes_only_what_the_marker_lists_and_never_a_users_file_in_the_way(tmp_path):
    out = tmp_path / "ds"
    out.mkdir()
    (out / "data.txt").write_text("vicdata's")
    (out / "mine.txt").write_text("the user's")
    outputs.mark(out, "dataset", files=["data.txt"])
    outputs.clear(out, "dataset")
    assert sorted(p.name for p in out.iterdir()) == [outputs.MARKER, "mine.txt"]
    (out / outputs.MARKER).write_text('{"kind": "dataset", "files": 3}')     # a marker that lists nothing readable
    outputs.clear(out, "dataset")
    assert (out / "mine.txt").read_text() == "the user's"
    (tmp_path / ".ds.old").write_text("a user's file where a killed run's old output would be")
    final = tmp_path / "final"
    final.mkdir()
    (final / "data.txt").write_text("new")
    with pytest.raises(outputs.OutputError, match="in the way"):
        outputs.replace(final, out, "dataset")
    assert (tmp_path / ".ds.old").read_text().startswith("a user's file") and (out / "mine.txt").exists()
