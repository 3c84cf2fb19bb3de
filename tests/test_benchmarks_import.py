"""Every benchmark and research probe imports against today's package. Fails if a script names
a module, function or constant the package no longer has; the scripts' work runs only under
``__main__``, so importing them is cheap."""
from __future__ import annotations

import importlib
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = sorted(ROOT.glob("benchmarks/*.py")) + sorted(ROOT.glob("research/probes/*.py"))


def test_the_benchmarks_and_the_probes_are_found():
    names = {p.stem for p in SCRIPTS}
    assert {"sim_throughput", "policy_latency", "teacher_validation", "reactive_frontier"} <= names


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_script_imports(script, monkeypatch):
    monkeypatch.syspath_prepend(str(script.parent))
    module = importlib.import_module(script.stem)
    assert module.__file__ == str(script)
    sys.modules.pop(script.stem, None)
