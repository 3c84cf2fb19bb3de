"""A fine-tuning killed with SIGKILL half-way and resumed ends where the uninterrupted run ends.

Runs ``vicdata finetune`` from the shipped student twice with the same options: once left alone,
once killed (``kill -9``) as soon as its resume checkpoint has passed half the steps, then
continued with ``--resume``. Prints the largest difference between the two final weight files
(0: the same weights), the wall time of each, and what the kill cost (the resumed run's total
over the uninterrupted one's).

    python benchmarks/finetune_resume.py [STEPS]        # default 200 000

Prints one JSON object as its last line.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from safetensors.numpy import load_file

from vicdata.errors import VicdataError
from vicdata.learn import resume_file
from vicdata.learn.finetune import RESUME


def command(out: Path, steps: int) -> list[str]:
    return [sys.executable, "-m", "vicdata.cli", "finetune", "--policy", "bc-force-all",
            "--surfaces", "train-flat+train-step+train-rock", "--steps", str(steps),
            "--eval-every", str(steps // 8), "--eval-episodes", "2", "--out", str(out)]


def checkpoint_steps(out: Path) -> int:
    """Steps done at the resume checkpoint in ``out`` (0 when there is none yet)."""
    try:
        return int(resume_file.read(out / RESUME)["done"])
    except (OSError, VicdataError):
        return 0


def main(steps: int = 200_000) -> dict:
    tmp = Path(tempfile.mkdtemp(prefix="vicdata-resume-"))
    env = {**os.environ, "HF_HUB_OFFLINE": "1"}
    t0 = time.perf_counter()
    subprocess.run(command(tmp / "whole", steps), check=True, env=env, capture_output=True)
    whole_s = time.perf_counter() - t0

    t0 = time.perf_counter()
    proc = subprocess.Popen(command(tmp / "killed", steps), env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    seen, at = 0.0, 0
    while proc.poll() is None:
        path = tmp / "killed" / RESUME
        if path.exists() and path.stat().st_mtime != seen:
            seen = path.stat().st_mtime
            at = checkpoint_steps(tmp / "killed")
            if at >= steps // 2:
                os.kill(proc.pid, signal.SIGKILL)
                proc.wait()
                break
        time.sleep(0.2)
    else:
        raise RuntimeError("the run ended before it could be killed half-way")
    killed_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    subprocess.run(command(tmp / "killed", steps) + ["--resume"], check=True, env=env, capture_output=True)
    resumed_s = time.perf_counter() - t0
    a, b = load_file(str(tmp / "whole" / "model.safetensors")), load_file(str(tmp / "killed" / "model.safetensors"))
    diff = max(float(abs(a[k].astype("float64") - b[k].astype("float64")).max()) for k in a)
    return {"steps": steps, "killed_at_steps": at, "max_weight_diff": diff, "identical": diff == 0.0,
            "whole_s": round(whole_s, 1), "killed_s": round(killed_s, 1), "resumed_s": round(resumed_s, 1),
            "killed_and_resumed_vs_whole": round((killed_s + resumed_s) / whole_s, 3)}


if __name__ == "__main__":
    r = main(int(sys.argv[1]) if len(sys.argv) > 1 else 200_000)
    print(f"{r['steps']} steps, killed at {r['killed_at_steps']}, resumed: largest weight difference "
          f"{r['max_weight_diff']:.3g} ({'identical' if r['identical'] else 'different'}); "
          f"whole {r['whole_s']} s, killed + resumed {r['killed_s'] + r['resumed_s']:.1f} s")
    print(json.dumps(r))
