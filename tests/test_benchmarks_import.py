"""Every benchmark script imports against today's package (session 17: `dataset_io.py` still
imported a helper that issue 17's refactor had moved, and nothing ran it). Fails if a benchmark
names a module, function or constant the package no longer has; the benchmarks' work runs only
under ``__main__``, so importing them is cheap."""
from __future__ import annotations

import importlib
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.mark.parametrize("script", sorted(p.stem for p in BENCHMARKS.glob("*.py")))
def test_benchmark_imports(script, monkeypatch):
    monkeypatch.syspath_prepend(str(BENCHMARKS))
    module = importlib.import_module(script)
    assert module.__file__ == str(BENCHMARKS / f"{script}.py")
    sys.modules.pop(script, None)
