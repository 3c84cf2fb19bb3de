"""Generation on Ray against local worker processes, in one run.

The same 64 planned episodes (the three training families, 15 s each) generated with ``--workers 2`` and with
``--executor ray`` on a local Ray instance of 2 CPUs; the two datasets are checked equal byte for
byte. Ray's start-up (``ray_init_s``) is measured on its own and not counted in ``ray_s``: a
cluster is up before work is sent to it. Prints one JSON object as its last line.

    python benchmarks/scale.py [EPISODES]
"""
from __future__ import annotations

import json
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")

from vicdata.generate import GenerateConfig, generate  # noqa: E402


def same_bytes(a: Path, b: Path) -> bool:
    fa = sorted(p.relative_to(a) for p in a.rglob("*") if p.is_file())
    fb = sorted(p.relative_to(b) for p in b.rglob("*") if p.is_file())
    return fa == fb and all((a / f).read_bytes() == (b / f).read_bytes() for f in fa)


def main(episodes: int = 64) -> dict:
    import ray

    tmp = Path(tempfile.mkdtemp(prefix="vicdata-scale-"))
    spec = dict(surfaces="train-flat+train-step+train-rock", episodes=episodes, seed=0)
    t0 = time.perf_counter()
    generate(GenerateConfig(**spec, workers=2), tmp / "local", progress=False)
    local_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    ray.init(num_cpus=2, include_dashboard=False, logging_level="ERROR", log_to_driver=False)
    init_s = time.perf_counter() - t0
    try:
        t0 = time.perf_counter()
        generate(GenerateConfig(**spec, workers=2, executor="ray"), tmp / "ray", progress=False)
        ray_s = time.perf_counter() - t0
    finally:
        ray.shutdown()
    equal = same_bytes(tmp / "local", tmp / "ray")
    import shutil
    shutil.rmtree(tmp, ignore_errors=True)
    return {"episodes": episodes, "local_s": round(local_s, 1), "ray_s": round(ray_s, 1),
            "ray_init_s": round(init_s, 1), "ray_vs_local": round(local_s / ray_s, 2), "same_bytes": equal}


if __name__ == "__main__":
    r = main(*(int(a) for a in sys.argv[1:]))
    print(f"{r['episodes']} episodes: --workers 2 {r['local_s']} s, --executor ray {r['ray_s']} s "
          f"(+ {r['ray_init_s']} s to start Ray) -> ray_vs_local {r['ray_vs_local']}; same bytes: {r['same_bytes']}")
    print(json.dumps(r))
