"""What a new user meets first: the README and docs say true things, the conventions of a Python
package hold, and the places where a newcomer tripped are fixed."""
from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import vicdata
from vicdata.cli import app
from vicdata.errors import VicdataError

ROOT = Path(__file__).resolve().parents[1]
HISTORY = re.compile("|".join([r"session [0-9]", r"issue #?[0-9]", "DESIGN \u00a7", "the auth" + "or"]), re.I)
"""Words of the development process that the product must not speak of."""


def _generate_script():
    spec = importlib.util.spec_from_file_location("docs_generate", ROOT / "docs" / "generate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_no_development_history_in_any_tracked_file():
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    hits = []
    for name in files:
        data = (ROOT / name).read_bytes() if (ROOT / name).is_file() else b""
        text = data.decode("utf-8", errors="replace")
        hits += [f"{name}: {m.group(0)!r}" for m in HISTORY.finditer(text)]
    assert not hits, hits[:10]


def test_the_history_pattern_finds_what_it_is_for():
    for text in ("Sess" + "ion 9", "iss" + "ue 11", "iss" + "ue #4", "see DESIGN \u00a73", "The auth" + "or decided"):
        assert HISTORY.search(text), text
    assert not HISTORY.search("a session-scoped fixture; the issue is the contact")


def test_readme_is_a_front_door():
    lines = (ROOT / "README.md").read_text().splitlines()
    assert len(lines) <= 350, len(lines)
    first_shell = next(i for i, line in enumerate(lines) if line.strip() in ("```bash", "```sh", "```shell"))
    assert first_shell < 40, first_shell
    for name in ("LICENSE", "CHANGELOG.md", "docs/cli.md", "research/README.md"):
        assert (ROOT / name).is_file(), name


def test_every_relative_link_in_the_docs_resolves():
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), *sorted((ROOT / "research").glob("*.md")),
             ROOT / "eval" / "README.md", ROOT / "models" / "README.md", ROOT / "CHANGELOG.md"]
    broken = []
    for page in pages:
        for target in re.findall(r"\]\(([^)\s]+)\)", page.read_text()):
            if re.match(r"^[a-z]+://|^#|^mailto:", target):
                continue
            path = (page.parent / target.split("#")[0]).resolve()
            if not path.exists():
                broken.append(f"{page.relative_to(ROOT)} -> {target}")
    assert not broken, broken


def test_the_cli_page_and_the_results_table_are_current():
    gen = _generate_script()
    assert (ROOT / "docs" / "cli.md").read_text() == gen.cli_markdown() + "\n", "run: python docs/generate.py"
    readme = (ROOT / "README.md").read_text()
    assert readme == gen.readme_with_table(readme), "run: python docs/generate.py"


def test_the_results_table_carries_the_reports_numbers():
    """Independent of the generator: the shipped student's paired difference in tilt on high
    friction to the best constant that keeps contact on heldout-flat (low k_l / mid k_a), its
    upper 95 % bound and the 10 % margin, recomputed here from metrics.csv, are what the README
    prints, with the verdict."""
    import pandas as pd
    t = pd.read_csv(ROOT / "eval" / "report-bc-force-all" / "metrics.csv")
    flat = t[t["surface_family"] == "heldout-flat"]
    a = flat[flat["policy"] == "bc-force-all"].set_index("episode")["high_friction_pitch_deg"]
    b = flat[flat["policy"] == "const low k_l / mid k_a"].set_index("episode")["high_friction_pitch_deg"]
    d = (a - b).dropna().to_numpy()                  # walls without a high-friction patch have no tilt there
    assert len(d) == 15                               # one of the 16 walls has no high-friction patch
    half = 2.1447866879169273 * d.std(ddof=1) / np.sqrt(len(d))         # t(0.975, 14)
    readme = (ROOT / "README.md").read_text()
    assert f"{d.mean():+.2f} (bound {d.mean() + half:+.2f}, margin {0.1 * b.mean():.2f})°" in readme
    assert d.mean() + half > 0.1 * b.mean() and "| **bc-force-all** | fail: " in readme


def test_version_license_changelog_and_typing_marker():
    res = CliRunner().invoke(app, ["--version"])
    assert res.exit_code == 0 and res.output.strip() == f"vicdata {vicdata.__version__}"
    assert "Apache License" in (ROOT / "LICENSE").read_text() and "Version 2.0" in (ROOT / "LICENSE").read_text()
    changelog = (ROOT / "CHANGELOG.md").read_text()
    assert f"## [{vicdata.__version__}]" in changelog
    assert (ROOT / "vicdata" / "py.typed").is_file()
    import tomllib
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert {"ray", "lerobot", "export", "all"} <= set(project["optional-dependencies"])


def test_a_missing_extra_is_one_line_naming_the_install(monkeypatch):
    from vicdata.executor import Executor
    from vicdata.extras import MissingExtra
    monkeypatch.setitem(sys.modules, "ray", None)                  # as if ray were not installed
    with pytest.raises(MissingExtra, match=r'--executor ray needs .ray.*pip install "vicdata\[ray\]"'):
        Executor("ray", 2)
    res = CliRunner().invoke(app, ["generate", "--surfaces", "train-flat", "--episodes", "1", "--out", "x",
                                   "--executor", "ray"])
    assert res.exit_code == 2 and res.output.count("\n") == 1 and 'pip install "vicdata[ray]"' in res.output


def test_the_environment_passes_gymnasiums_checker():
    import gymnasium
    from gymnasium.utils.env_checker import check_env
    env = gymnasium.make("vicdata/WallSlide-v0", surfaces="train-flat", cfg={"task": {"duration_s": 3}})
    check_env(env.unwrapped, skip_render_check=True)
    # and the contract it checks, in numbers: a seeded reset fixes the unseeded ones after it
    first = [env.reset(seed=123)[0], env.reset()[0], env.reset()[0]]
    again = [env.reset(seed=123)[0], env.reset()[0], env.reset()[0]]
    for a, b in zip(first, again):
        np.testing.assert_array_equal(a, b)
    assert env.reset(seed=123)[1]["episode_seed"] == 123


def test_a_student_acts_on_the_environments_own_observation_and_on_a_batch():
    from vicdata.sim.wallslide import load
    env = load("eval-3patch", seed=0, cfg=None)
    ts = env.reset()
    one = vicdata.Student.from_pretrained("bc-force-all")
    batch = vicdata.Student.from_pretrained("bc-force-all")
    for _ in range(60):
        gains = one.act(ts.observation)
        batched = batch.act({k: np.stack([np.asarray(v)] * 3) for k, v in ts.observation.items()})
        assert gains.shape == (2,) and batched.shape == (3, 2)
        np.testing.assert_allclose(batched, np.stack([gains] * 3), rtol=0, atol=1e-6)   # float32 BLAS by batch size
        ts = env.step(gains)
    assert 0.0 <= gains.min() and gains.max() <= 1.0


def test_shipped_models_resolve_by_name_from_any_directory(tmp_path, monkeypatch):
    from vicdata.policies.factory import parse_policy
    monkeypatch.chdir(tmp_path)
    student = parse_policy("bc-force-all")
    assert student.name == "bc-force-all"
    with pytest.raises(VicdataError, match="did you mean 'bc-force-all'"):
        parse_policy("bc-forc-all")
    with pytest.raises(VicdataError, match="alias of 'teacher'.*did you mean 'handcrafted'"):
        parse_policy("handcraft")


def test_a_slice_that_selects_no_episode_is_refused():
    from vicdata.data.splits import select_episodes
    splits = {"train": [0, 1, 2, 3, 4, 5, 6, 7], "validation": [8], "test": [9]}
    assert select_episodes("validation[:100%]", splits, 10) == [8]
    with pytest.raises(VicdataError, match=r"split 'validation\[:50%\]': selects no episode \(validation has 1 "
                                           r"episode\); widen the slice or use 'validation'"):
        select_episodes("validation[:50%]", splits, 10)
    with pytest.raises(VicdataError, match="selects no episode"):
        select_episodes("train[8:]", splits, 10)
    assert select_episodes("validation", {"train": [0, 1], "validation": [], "test": []}, 2) == []
