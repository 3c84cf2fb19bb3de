"""The README and the reference pages run as written: the quick start's commands verbatim in a
fresh directory, and every Python block of README.md and docs/ in a fresh namespace (so no block
can use a name it never defines). How long the quick start takes is measured by
``benchmarks/quickstart.py``, not here."""
from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
spec = importlib.util.spec_from_file_location("docs_generate", ROOT / "docs" / "generate.py")
gen = importlib.util.module_from_spec(spec)
spec.loader.exec_module(gen)

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BLOCKS = [(page, i, code) for page in PAGES for i, code in enumerate(gen.code_blocks(page.read_text(), "python"))]


def test_the_quick_start_runs_verbatim_and_writes_what_it_says(tmp_path):
    script = gen.quick_start()
    assert script.count("vicdata ") >= 3
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
    res = subprocess.run(["bash", "-e", "-c", script], cwd=tmp_path, env=env, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr[-2000:]
    for path in ("qs/data/meta/info.json", "qs/student/model.safetensors", "qs/eval/summary.md",
                 "qs/eval/histories.png", "qs/eval/scatter.png", "qs/eval/rollouts/meta/info.json"):
        assert (tmp_path / path).is_file(), path
    readme = (ROOT / "README.md").read_text()
    # what the README shows it printing is what it prints
    assert "episodes   12" in res.stdout and "episodes   12" in readme
    assert "*student*: return higher than const mid k_l / mid k_a" in res.stdout


def test_the_pages_have_python_blocks():
    assert any(page.name == "README.md" for page, _, _ in BLOCKS)
    assert len(BLOCKS) >= 3


@pytest.fixture(scope="module")
def shared_home(tmp_path_factory):
    """One data home for every block, so a catalogue dataset is generated once."""
    return tmp_path_factory.mktemp("blocks-home")


@pytest.mark.parametrize("page,index,code", BLOCKS, ids=[f"{p.relative_to(ROOT)}#{i}" for p, i, _ in BLOCKS])
def test_python_block_runs(page, index, code, tmp_path, monkeypatch, shared_home):
    """Run from a directory that looks like the repository (its committed folders linked in), so
    paths such as ``models/bc-force-all/export`` resolve and what a block writes stays out of it."""
    for name in ("models", "datasets", "eval", "research"):
        (tmp_path / name).symlink_to(ROOT / name)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("VICDATA_HOME", str(shared_home))
    exec(compile(code, f"{page.name} block {index}", "exec"), {"__name__": "__main__"})
