"""Per-call latency of one control tick at batch 1 on one thread: the Python student
(``Student.act`` + the safety layer), torch eager (the MLP alone), the ONNX export under
onnxruntime, and the compiled C export (timed in C with clock_gettime by a small program).
Inputs are recorded frames of a dataset, replayed in order; 10 000 timed calls after 1 000 of
warm-up each, in ROUNDS interleaved rounds; each engine reports its best round (this shared
2-core machine's speed drifts between minutes by up to 2x), with Python's cyclic garbage collector
paused during the timed calls. Prints one JSON object as its last line.

    python benchmarks/policy_latency.py [MODEL_DIR] [CALLS]
"""
from __future__ import annotations

import gc
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402
import torch  # noqa: E402

from vicdata.config import SimConfig  # noqa: E402
from vicdata.control.gains import filter_gains  # noqa: E402
from vicdata.deploy.export import export_policy, load_student  # noqa: E402
from vicdata.policies.exported import OnnxRunner  # noqa: E402
from vicdata.deploy.onboard import from_student, pack_inputs  # noqa: E402

TIMER = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "vicdata_policy.h"
static int cmp(const void *a, const void *b) { double x = *(const double *)a, y = *(const double *)b; return (x > y) - (x < y); }
int main(int argc, char **argv) {
  int rows = atoi(argv[1]), calls = atoi(argv[2]), warm = atoi(argv[3]), i, k;
  float *in = malloc(sizeof(float) * rows * VICDATA_POLICY_N_INPUTS), s[VICDATA_POLICY_N_STATE], g[2];
  double *dt = malloc(sizeof(double) * calls), sink = 0;
  FILE *f = fopen(argv[4], "rb");
  if (fread(in, sizeof(float), rows * VICDATA_POLICY_N_INPUTS, f) != (size_t)(rows * VICDATA_POLICY_N_INPUTS)) return 1;
  fclose(f);
  vicdata_policy_reset(s);
  for (k = 0; k < warm + calls; ++k) {
    struct timespec a, b;
    const float *x = in + (k % rows) * VICDATA_POLICY_N_INPUTS;
    if (k % rows == 0) vicdata_policy_reset(s);
    clock_gettime(CLOCK_MONOTONIC, &a);
    vicdata_policy_step(x, s, g);
    clock_gettime(CLOCK_MONOTONIC, &b);
    sink += g[0];
    if (k >= warm) dt[k - warm] = (b.tv_sec - a.tv_sec) * 1e6 + (b.tv_nsec - a.tv_nsec) * 1e-3;
  }
  qsort(dt, calls, sizeof(double), cmp);
  printf("%.4f %.4f %.4f %g\n", dt[calls / 2], dt[(int)(calls * 0.99)], dt[calls - 1], sink);
  (void)i; return 0;
}
"""


def percentiles(samples: list[float]) -> tuple[float, float]:
    a = np.sort(np.asarray(samples) * 1e6)
    return float(np.percentile(a, 50)), float(np.percentile(a, 99))


ROUNDS = 3


def main(model: str = "models/bc-force-all", calls: int = 10_000, warm: int = 1_000) -> dict:
    torch.set_num_threads(1)
    from vicdata.data.load import load_dataset
    from vicdata.generate import GenerateConfig, generate

    tmp = Path(tempfile.mkdtemp(prefix="vicdata-latency-"))
    generate(GenerateConfig(surfaces="train-flat", episodes=2, seed=5, sim={"task": {"duration_s": 15.0}}),
             tmp / "ds", progress=False)
    ds = load_dataset(tmp / "ds", "all")
    student = load_student(model)
    step = from_student(student)
    signals = {i["signal"]: ds.numpy(f"observation.{i['signal']}") for i in step.inputs}
    rows = pack_inputs(step.inputs, signals)
    cfg = SimConfig()
    out = {"model": model, "calls": calls, "warmup": warm, "rows": len(rows)}

    export_policy(model, ["onnx", "c"], tmp / "export")
    runner = OnnxRunner(tmp / "export")
    rows32 = rows.astype(np.float32)
    (tmp / "timer.c").write_text(TIMER)
    rows32.tofile(tmp / "rows.bin")
    subprocess.run(["cc", "-std=c99", "-O2", "-o", str(tmp / "timer"), str(tmp / "timer.c"),
                    str(tmp / "export" / "vicdata_policy.c"), f"-I{tmp / 'export'}", "-lm"], check=True)
    obs_rows = [{s: v[k:k + 1].astype(np.float64) for s, v in signals.items()} for k in range(len(rows))]
    x = torch.as_tensor(student.pipeline.transform(signals)[:1], dtype=torch.float32)

    def python_round():
        # Student.act (features, network, output filter) + the simulator's safety layer
        applied, samples = np.full((1, 2), 0.5), []
        for k in range(warm + calls):
            obs = obs_rows[k % len(rows)]
            obs["time"] = np.array([[float(k % len(rows))]])
            t0 = time.perf_counter()
            applied = filter_gains(applied, student.act(obs), cfg.controller, cfg.task.control_dt)
            t1 = time.perf_counter()
            if k >= warm:
                samples.append(t1 - t0)
        return percentiles(samples)

    def torch_round():                   # the network alone on a prepared feature row
        samples = []
        with torch.no_grad():
            for k in range(warm + calls):
                t0 = time.perf_counter()
                student.module(x)
                t1 = time.perf_counter()
                if k >= warm:
                    samples.append(t1 - t0)
        return percentiles(samples)

    def onnx_round():
        state, samples = runner.reset(), []
        for k in range(warm + calls):
            t0 = time.perf_counter()
            _, state = runner.step(rows32[k % len(rows)], state)
            t1 = time.perf_counter()
            if k >= warm:
                samples.append(t1 - t0)
        return percentiles(samples)

    def c_round():
        p50, p99, worst, _ = subprocess.run([str(tmp / "timer"), str(len(rows)), str(calls), str(warm),
                                             str(tmp / "rows.bin")], capture_output=True, text=True,
                                            check=True).stdout.split()
        return float(p50), float(p99)

    best = {}
    for _ in range(ROUNDS):
        for name, fn in (("python", python_round), ("torch", torch_round), ("onnx", onnx_round), ("c", c_round)):
            gc.collect()
            gc.disable()                 # the cyclic collector's pauses are the interpreter's, not the policy's
            try:
                p50, p99 = fn()
            finally:
                gc.enable()
            if name not in best or p50 < best[name][0]:
                best[name] = (p50, p99)
    for name, (p50, p99) in best.items():
        out[f"{name}_p50_us"], out[f"{name}_p99_us"] = p50, p99
    out["rounds"] = ROUNDS
    out = {k: (round(v, 3) if isinstance(v, float) else v) for k, v in out.items()}
    out["onnx_vs_python_p50"] = round(out["python_p50_us"] / out["onnx_p50_us"], 1)
    out["c_vs_python_p50"] = round(out["python_p50_us"] / out["c_p50_us"], 1)
    return out


if __name__ == "__main__":
    args = sys.argv[1:]
    r = main(args[0] if args else "models/bc-force-all", int(args[1]) if len(args) > 1 else 10_000)
    for k in ("python", "torch", "onnx", "c"):
        print(f"{k:7s} p50 {r[f'{k}_p50_us']:9.3f} us   p99 {r[f'{k}_p99_us']:9.3f} us")
    print(f"targets: c_p99_us <= 5 ({r['c_p99_us']}), onnx_p99_us <= 100 ({r['onnx_p99_us']}); "
          f"the 100 Hz tick is 10 000 us")
    print(json.dumps(r))
