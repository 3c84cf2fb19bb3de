"""The exported C policy as the vehicle runs it: one tick per 10 ms against the clock.

1. Recorded inputs: one held-out episode flown by the shipped student in the simulator, packed in
   the export's input order. The harness (vicdata.deploy.harness, the export's C and a small
   main) ticks through them at 100 Hz for 60 s against the monotonic clock (absolute deadlines)
   and reports the step time's p50 / p99 / max and the deadline misses.
2. The worst case: 10^6 ticks of inputs outside any training range (NaN, +-inf, +-1e30, zero
   force, +-1e3 noise): non-finite outputs, outputs outside the gain ranges, slew violations, the
   largest step time.

    python benchmarks/onboard_loop.py [--export models/bc-force-all/export] [--seconds 60]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("HF_HUB_OFFLINE", "1")

from vicdata.deploy import harness  # noqa: E402
from vicdata.deploy.onboard import pack_inputs  # noqa: E402
from vicdata.policies.exported import read_export  # noqa: E402
from vicdata.policies.factory import parse_policy  # noqa: E402
from vicdata.sim.batched import run_batch  # noqa: E402
from vicdata.surfaces import load_surfaces  # noqa: E402


def recorded_rows(model: str, doc: dict, surfaces: str = "heldout-rock", seed: int = 0):
    result = run_batch(load_surfaces(surfaces)[:1], [seed], parse_policy(model))[0]
    return pack_inputs(doc["inputs"], result.steps)


def main(export: Path, model: str, seconds: float, adversarial_steps: int) -> dict:
    doc = read_export(export)
    work = Path(tempfile.mkdtemp(prefix="vicdata-onboard-"))
    binary = harness.build(export, work / "harness")
    rows = recorded_rows(model, doc)
    loop = harness.clock(binary, rows, work, seconds, doc["fps"])
    worst = harness.adversarial(binary, doc, adversarial_steps)
    out = {"export": str(export), "recorded_ticks": len(rows), "clock": loop, "adversarial": worst,
           "p99_us": loop["p99_ns"] / 1e3, "p99_target_us": 5.0}
    print(json.dumps(out, indent=1))
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--export", type=Path, default=ROOT / "models" / "bc-force-all" / "export")
    ap.add_argument("--model", default="bc-force-all", help="the student that flies the recorded episode")
    ap.add_argument("--seconds", type=float, default=60.0)
    ap.add_argument("--adversarial-steps", type=int, default=1_000_000)
    a = ap.parse_args()
    main(a.export, a.model, a.seconds, a.adversarial_steps)
