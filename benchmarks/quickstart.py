"""The README's quick start, run verbatim in a fresh directory with a fresh data home, timed
command by command against its limit of 180 s on 2 cores.

    python benchmarks/quickstart.py

Prints one JSON object as its last line: each command's seconds, the total and
``total_vs_limit`` (the total over 180 s; at most 1 is the target).
"""
from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LIMIT_S = 180.0


def commands() -> list[str]:
    """The quick start's shell block, one command per entry (continuation lines joined)."""
    spec = importlib.util.spec_from_file_location("docs_generate", ROOT / "docs" / "generate.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    return [c.strip() for c in gen.quick_start().replace("\\\n", " ").splitlines() if c.strip()]


def main() -> dict:
    with tempfile.TemporaryDirectory(prefix="vicdata-quickstart-") as tmp:
        env = dict(os.environ, VICDATA_HOME=str(Path(tmp) / "home"),
                   PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}")
        times = {}
        for cmd in commands():
            t0 = time.perf_counter()
            subprocess.run(["bash", "-e", "-c", cmd], cwd=tmp, env=env, check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            times[" ".join(cmd.split()[:2])] = round(time.perf_counter() - t0, 1)
    total = sum(times.values())
    result = {"seconds": times, "total_s": round(total, 1), "limit_s": LIMIT_S,
              "total_vs_limit": round(total / LIMIT_S, 2)}
    for name, s in times.items():
        print(f"{name:20s} {s:7.1f} s")
    print(f"{'total':20s} {total:7.1f} s (limit {LIMIT_S:.0f} s)")
    print(json.dumps(result))
    return result


if __name__ == "__main__":
    main()
