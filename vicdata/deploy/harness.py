"""A small C program around an export's C, as it would run on the vehicle's companion computer.

Three modes, one binary (built for this machine with ``cc``, or for another with a cross
compiler, e.g. ``aarch64-linux-gnu-gcc -static``, and run under ``qemu-aarch64``):

* ``replay IN OUT``: every row of IN (float32, ``n_inputs`` per tick) through the step from a
  reset, the gains (float32, 2 per tick) to OUT;
* ``clock IN SECONDS HZ``: the rows of IN in a loop, one tick per period against the monotonic
  clock (absolute deadlines), for SECONDS; prints the step time's p50, p99 and max and the
  deadline misses (a tick whose step ends after its deadline) as JSON;
* ``adversarial STEPS SEED LOW_KL HIGH_KL LOW_KA HIGH_KA SLEW WRENCH``: STEPS ticks of inputs drawn outside
  any training range (NaN, +-inf, +-1e30, zero force, uniform noise of +-1e3), a reset every 1 000
  ticks; prints the non-finite outputs, the outputs outside the gain ranges, the ticks whose gain
  changed by more than the slew limit, and the step time's max, as JSON.
"""
from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np

from vicdata.policies.exported import ExportError, compiler, read_export

SOURCE = r"""
#define _GNU_SOURCE
#include <math.h>
#include <sched.h>
#include <sys/mman.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include "vicdata_policy.h"

#define NI VICDATA_POLICY_N_INPUTS
#define NS VICDATA_POLICY_N_STATE

static int64_t now_ns(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (int64_t)t.tv_sec * 1000000000LL + t.tv_nsec;
}

static int cmp64(const void *a, const void *b) {
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

static float *read_rows(const char *path, long *rows) {
    FILE *f = fopen(path, "rb");
    if (!f) { fprintf(stderr, "%s: cannot open\n", path); exit(2); }
    fseek(f, 0, SEEK_END);
    long bytes = ftell(f);
    fseek(f, 0, SEEK_SET);
    *rows = bytes / (long)(sizeof(float) * NI);
    float *x = malloc((size_t)bytes);
    if (!x || fread(x, sizeof(float) * NI, (size_t)*rows, f) != (size_t)*rows) { fprintf(stderr, "%s: short\n", path); exit(2); }
    fclose(f);
    return x;
}

static uint64_t rng = 88172645463325252ULL;
static double uniform(void) {          /* xorshift64*: [0, 1) */
    rng ^= rng >> 12; rng ^= rng << 25; rng ^= rng >> 27;
    return (double)((rng * 2685821657736338717ULL) >> 11) / 9007199254740992.0;
}

static float wild(void) {
    double u = uniform();
    if (u < 0.1) return NAN;
    if (u < 0.15) return INFINITY;
    if (u < 0.2) return -INFINITY;
    if (u < 0.3) return 1e30f;
    if (u < 0.4) return -1e30f;
    if (u < 0.5) return 0.0f;
    return (float)(2000.0 * uniform() - 1000.0);
}

int main(int argc, char **argv) {
    float s[NS], g[2];
    if (argc == 4 && strcmp(argv[1], "replay") == 0) {
        long rows;
        float *x = read_rows(argv[2], &rows);
        FILE *out = fopen(argv[3], "wb");
        if (!out) { fprintf(stderr, "%s: cannot write\n", argv[3]); return 2; }
        vicdata_policy_reset(s);
        for (long k = 0; k < rows; ++k) {
            vicdata_policy_step(x + k * NI, s, g);
            fwrite(g, sizeof(float), 2, out);
        }
        fclose(out);
        return 0;
    }
    if (argc == 5 && strcmp(argv[1], "clock") == 0) {
        long rows;
        float *x = read_rows(argv[2], &rows);
        double seconds = atof(argv[3]), hz = atof(argv[4]);
        long ticks = (long)(seconds * hz), misses = 0;
        int64_t period = (int64_t)(1e9 / hz), *dt = malloc(sizeof(int64_t) * (size_t)ticks);
        int64_t spin = 200000;             /* wake 200 us early and spin to the tick: the core stays awake */
        struct sched_param prio = {.sched_priority = 80};
        int locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
        int fifo = sched_setscheduler(0, SCHED_FIFO, &prio) == 0;
        memset(dt, 0, sizeof(int64_t) * (size_t)ticks);   /* touch every page before the loop */
        struct timespec wake;
        clock_gettime(CLOCK_MONOTONIC, &wake);
        int64_t deadline = (int64_t)wake.tv_sec * 1000000000LL + wake.tv_nsec;
        vicdata_policy_reset(s);
        for (long k = 0; k < ticks; ++k) {
            deadline += period;
            int64_t t0 = now_ns();
            vicdata_policy_step(x + (k % rows) * NI, s, g);
            int64_t t1 = now_ns();
            dt[k] = t1 - t0;
            if (t1 > deadline) ++misses;
            if (k % rows == rows - 1) vicdata_policy_reset(s);
            int64_t early = deadline - spin;
            wake.tv_sec = early / 1000000000LL;
            wake.tv_nsec = early % 1000000000LL;
            clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, NULL);
            while (now_ns() < deadline) { }
        }
        qsort(dt, (size_t)ticks, sizeof(int64_t), cmp64);
        printf("{\"ticks\": %ld, \"p50_ns\": %lld, \"p99_ns\": %lld, \"max_ns\": %lld, \"deadline_misses\": %ld, "
               "\"memory_locked\": %s, \"sched_fifo\": %s, \"spin_ns\": %lld}\n",
               ticks, (long long)dt[ticks / 2], (long long)dt[(long)(ticks * 0.99)], (long long)dt[ticks - 1], misses,
               locked ? "true" : "false", fifo ? "true" : "false", (long long)spin);
        return 0;
    }
    if (argc == 10 && strcmp(argv[1], "adversarial") == 0) {
        long steps = atol(argv[2]);
        rng ^= (uint64_t)atoll(argv[3]) * 0x9E3779B97F4A7C15ULL;
        float lo[2] = {(float)atof(argv[4]), (float)atof(argv[6])}, hi[2] = {(float)atof(argv[5]), (float)atof(argv[7])};
        double slew = atof(argv[8]);
        long nonfinite = 0, outside = 0, slewed = 0;
        int64_t worst = 0;
        float x[NI], prev[2] = {0, 0};
        int wrench = atoi(argv[9]);
        for (long k = 0; k < steps; ++k) {
            if (k % 1000 == 0) {
                vicdata_policy_reset(s);
                prev[0] = prev[1] = NAN;
            }
            double mode = uniform();
            for (int i = 0; i < NI; ++i) x[i] = mode < 0.5 ? wild() : (float)(2.0 * uniform() - 1.0);
            if (mode > 0.9 && wrench >= 0) for (int i = wrench; i < wrench + 6 && i < NI; ++i) x[i] = 0.0f;  /* no force */
            int64_t t0 = now_ns();
            vicdata_policy_step(x, s, g);
            int64_t t1 = now_ns();
            if (t1 - t0 > worst) worst = t1 - t0;
            for (int i = 0; i < 2; ++i) {
                if (!isfinite(g[i])) { ++nonfinite; continue; }
                if (g[i] < lo[i] - 1e-3f || g[i] > hi[i] + 1e-3f) ++outside;
                if (isfinite(prev[i]) && fabs((g[i] - prev[i]) / (hi[i] - lo[i])) > slew * 1.0001 + 1e-6) ++slewed;
                prev[i] = g[i];
            }
        }
        printf("{\"steps\": %ld, \"non_finite_outputs\": %ld, \"outside_range\": %ld, \"slew_violations\": %ld, "
               "\"max_step_ns\": %lld}\n", steps, nonfinite, outside, slewed, (long long)worst);
        return 0;
    }
    fprintf(stderr, "usage: %s replay IN OUT | clock IN SECONDS HZ | adversarial STEPS SEED LO_KL HI_KL LO_KA HI_KA SLEW "
            "WRENCH_OFFSET\n",
            argv[0]);
    return 2;
}
"""


def build(export: str | Path, out: str | Path, cc: str | None = None, extra: tuple[str, ...] = ()) -> Path:
    """The harness linked with the export's C, at ``out`` (``cc``: the compiler, e.g. a cross
    compiler; ``extra``: flags such as ``-static``)."""
    export, out = Path(export), Path(out)
    read_export(export)
    if not (export / "vicdata_policy.c").is_file():
        raise ExportError(f"{export}: no vicdata_policy.c (export with --format c)")
    cc = cc or compiler()
    out.parent.mkdir(parents=True, exist_ok=True)
    main = out.with_suffix(".main.c")
    main.write_text(SOURCE)
    cmd = [cc, "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", *extra, "-I", str(export), "-o", str(out),
           str(main), str(export / "vicdata_policy.c"), "-lm"]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise ExportError(f"{main}: {cc} failed: {res.stderr.strip().splitlines()[:3]}")
    return out


def replay(binary: str | Path, rows: np.ndarray, work: str | Path, runner: tuple[str, ...] = ()) -> np.ndarray:
    """Gains (T, 2) of the harness over input rows (T, N): ``runner`` prefixes the command (e.g.
    ``("qemu-aarch64",)``)."""
    work = Path(work)
    src, dst = work / "inputs.f32", work / "gains.f32"
    np.ascontiguousarray(rows, dtype=np.float32).tofile(src)
    res = subprocess.run([*runner, str(binary), "replay", str(src), str(dst)], capture_output=True, text=True)
    if res.returncode != 0:
        raise ExportError(f"{binary} replay failed: {res.stderr.strip()}")
    return np.fromfile(dst, dtype=np.float32).reshape(-1, 2)


def clock(binary: str | Path, rows: np.ndarray, work: str | Path, seconds: float, hz: float) -> dict:
    src = Path(work) / "inputs.f32"
    np.ascontiguousarray(rows, dtype=np.float32).tofile(src)
    res = subprocess.run([str(binary), "clock", str(src), f"{seconds:g}", f"{hz:g}"], capture_output=True, text=True,
                         check=True)
    return json.loads(res.stdout)


def adversarial(binary: str | Path, doc: dict, steps: int, seed: int = 0) -> dict:
    ranges = [g["range"] for g in doc["outputs"]["gains"]]
    wrench = next((i["offset"] for i in doc["inputs"] if i["signal"] == "wrench"), -1)
    args = [str(steps), str(seed), *(f"{v:g}" for r in ranges for v in r), f"{doc['safety_layer']['slew_per_tick']!r}",
            str(wrench)]
    res = subprocess.run([str(binary), "adversarial", *args], capture_output=True, text=True, check=True)
    return json.loads(res.stdout)
