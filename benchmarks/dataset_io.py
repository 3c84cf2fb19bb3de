"""Dataset I/O, measured in one run on the same frames.

* write: vicdata's pyarrow writer vs LeRobot's own create/add_frame/save_episode/finalize;
* read: random training minibatches (256 frames) from vicdata's loader vs
  ``LeRobotDataset.__getitem__`` (256 calls, collated), each timed end to end from the files:
  opening the dataset directory (a copy of its own) and reading the same minibatches, the first
  time (vicdata converts the parquet into its column files, HF ``datasets`` into its Arrow
  cache) and again (both caches exist);
* generate: end-to-end ``generate`` frames/s (stepping, online features, staging, assembly)
  vs the batched stepper alone on the same episodes;
* memory: a dataset of >= 1 M frames (the generated episodes written again and again
  with vicdata's writer) opened in a fresh process (after opening a small one, so imports are
  not counted): RSS growth per million frames of ``load_dataset(..., "all")`` plus one 256-frame
  minibatch of every column, the first time (the column files are converted from the parquet,
  streaming) and again (they are only mapped). Private (anonymous) memory is the target's
  figure; the mapped file pages around the frames read (page cache the kernel reclaims; a
  random minibatch touches most pages of a narrow column) are reported beside it.

Prints one JSON object as its last line.
"""
from __future__ import annotations

import json
import os
import shutil
import tempfile
import time
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")

import numpy as np  # noqa: E402
import torch  # noqa: E402

from vicdata.generate import GenerateConfig, episode_seed, generate  # noqa: E402
from vicdata.policies.factory import teacher_policy  # noqa: E402
from vicdata.data.lerobot_v3 import DEFAULT_FEATURES, DatasetFiles  # noqa: E402
from vicdata.data.load import load_dataset  # noqa: E402
from vicdata.config import SimConfig  # noqa: E402
from vicdata.sim.batched import run_batch  # noqa: E402
from vicdata.surfaces import load_surfaces  # noqa: E402


def episodes_of(ds) -> list[dict[str, np.ndarray]]:
    feats = [c for c in ds.columns if c not in DEFAULT_FEATURES]
    return [{c: ds.numpy(c)[sl] for c in feats} for sl in ds.episode_slices().values()]


def main(episodes: int = 16, seconds: float = 10.0, batches: int = 30, big_target: int = 1_000_000) -> dict:
    tmp = Path(tempfile.mkdtemp(prefix="vicdata-bench-"))
    os.environ["VICDATA_HOME"] = str(tmp / "home")       # the column files go with the rest
    config = GenerateConfig(surfaces="train-flat", episodes=episodes, seed=0,
                            sim={"task": {"duration_s": seconds}}, batch_size=episodes)

    # generate end to end vs the stepper alone (same episodes, same threads)
    sim = SimConfig.from_dict(config.sim)
    surfaces = load_surfaces(config.surfaces)
    picks = [surfaces[i % len(surfaces)] for i in range(episodes)]
    seeds = [episode_seed(config.seed, i) for i in range(episodes)]
    t0 = time.perf_counter()
    results = run_batch(picks, seeds, teacher_policy(config.teacher), sim, nthread=2)
    stepper_fps = sum(r.length for r in results) / (time.perf_counter() - t0)
    t0 = time.perf_counter()
    generate(config, tmp / "gen", progress=False)
    gen_time = time.perf_counter() - t0
    ds = load_dataset(tmp / "gen", "all")
    frames = len(ds)
    generate_fps = frames / gen_time

    # write: the same frames through both writers
    info = json.loads((tmp / "gen" / "meta" / "info.json").read_text())
    features = {k: v for k, v in info["features"].items() if k not in DEFAULT_FEATURES}
    eps = episodes_of(ds)
    t0 = time.perf_counter()
    files = DatasetFiles(tmp / "vic-write", features, fps=100)
    for e in eps:
        files.add_episode(e, task="slide")
    files.finish()
    vic_write = frames / (time.perf_counter() - t0)

    from lerobot.datasets.lerobot_dataset import LeRobotDataset
    lr_feats = {k: {"dtype": v["dtype"], "shape": tuple(v["shape"]), "names": v["names"]} for k, v in features.items()}
    t0 = time.perf_counter()
    lr = LeRobotDataset.create("local/bench", fps=100, features=lr_feats, root=tmp / "lr-write", use_videos=False)
    for e in eps:
        n = len(next(iter(e.values())))
        for i in range(n):
            lr.add_frame({**{k: v[i].reshape(lr_feats[k]["shape"]) for k, v in e.items()}, "task": "slide"})
        lr.save_episode()
    lr.finalize()
    lr_write = frames / (time.perf_counter() - t0)

    # read, end to end from the files on both sides: open the directory, then the same random
    # minibatches of 256 frames; first on a fresh copy (each converts into its cache), then again
    rng = np.random.default_rng(0)
    idx = [rng.integers(0, frames, 256) for _ in range(batches)]

    def vic_read_all(root):
        d = load_dataset(root, "all")
        for b in idx:
            d.batch(b)

    def lr_read_all(root):
        d = LeRobotDataset("local/read", root=root)
        for b in idx:
            torch.utils.data.default_collate([d[int(i)] for i in b])

    read = {}
    for side, read_all in (("vicdata", vic_read_all), ("lerobot", lr_read_all)):
        copy = tmp / f"read-{side}"
        shutil.copytree(tmp / "gen", copy)
        for when in ("first", "again"):
            t0 = time.perf_counter()
            read_all(copy)
            read[side, when] = time.perf_counter() - t0
    read_fps = {k: batches * 256 / v for k, v in read.items()}
    vic_read, lr_read = read_fps["vicdata", "again"], read_fps["lerobot", "again"]

    big, big_frames = _big_dataset(tmp, features, eps, frames, big_target)
    first, again = _open_rss(big, tmp / "gen"), _open_rss(big, tmp / "gen")
    per_m = big_frames / 1e6

    out = {
        "frames": frames,
        "read_first_s": {side: round(read[side, "first"], 3) for side in ("vicdata", "lerobot")},
        "read_s": {side: round(read[side, "again"], 3) for side in ("vicdata", "lerobot")},
        "big_frames": big_frames,
        "first_open_s": first["seconds"], "open_s": again["seconds"],
        # private memory: what the loader holds (the arrays of the in-memory loader were this)
        "first_open_rss_mb_per_million_frames": round(first["anon_mb"] / per_m, 1),
        "open_rss_mb_per_million_frames": round(again["anon_mb"] / per_m, 1),
        # mapped file pages (the page cache around the frames read; the kernel reclaims them)
        "open_rss_file_mb_per_million_frames": round(again["file_mb"] / per_m, 1),
        "open_only_rss_mb_per_million_frames": round(again["open_mb"] / per_m, 1),
        "vicdata_write_fps": round(vic_write), "lerobot_write_fps": round(lr_write),
        "write_vs_lerobot": round(vic_write / lr_write, 1),
        "vicdata_read_fps": round(vic_read), "lerobot_read_fps": round(lr_read),
        "read_vs_lerobot": round(vic_read / lr_read, 1),
        "vicdata_first_read_fps": round(read_fps["vicdata", "first"]),
        "lerobot_first_read_fps": round(read_fps["lerobot", "first"]),
        "first_read_vs_lerobot": round(read_fps["vicdata", "first"] / read_fps["lerobot", "first"], 1),
        "generate_fps": round(generate_fps), "stepper_fps": round(stepper_fps),
        "generate_vs_stepper": round(generate_fps / stepper_fps, 3),
    }
    shutil.rmtree(tmp, ignore_errors=True)
    return out


def _big_dataset(tmp: Path, features: dict, eps: list, frames: int, target: int = 1_000_000) -> tuple[Path, int]:
    """>= ``target`` frames: the generated episodes written again and again."""
    files = DatasetFiles(tmp / "big", features, fps=100)
    total = 0
    while total < target:
        for e in eps:
            files.add_episode(e, task="slide")
        total += frames
    files.finish()
    return tmp / "big", total


PROBE = """
import json, sys, time
import numpy as np
def mem():
    d = {}
    for line in open('/proc/self/status'):
        if line.startswith(('RssAnon', 'RssFile', 'VmRSS')):
            k, v = line.split(':')
            d[k] = int(v.split()[0]) / 1024
    return d
from vicdata.data.load import load_dataset
warm = load_dataset(sys.argv[2], 'all')            # every import and code path once, on a small dataset
warm.batch(np.arange(4))
before = mem()
t0 = time.perf_counter()
ds = load_dataset(sys.argv[1], 'all')
opened = mem()
ds.batch(np.random.default_rng(0).integers(0, len(ds), 256))
seconds = time.perf_counter() - t0
after = mem()
print(json.dumps({"seconds": round(seconds, 3), "open_mb": round(opened['VmRSS'] - before['VmRSS'], 1),
                  "anon_mb": round(after['RssAnon'] - before['RssAnon'], 1),
                  "file_mb": round(after['RssFile'] - before['RssFile'], 1)}))
"""


def _open_rss(path: Path, small: Path) -> dict:
    """RSS growth of opening ``path`` and reading one minibatch of every column, in a fresh process
    after the same on ``small`` (so imports and first-call costs, the same for any dataset, are
    not counted): anonymous (private) memory and mapped file pages apart."""
    import subprocess
    import sys
    res = subprocess.run([sys.executable, "-c", PROBE, str(path), str(small)], capture_output=True, text=True,
                         check=True, env={**os.environ})
    return json.loads(res.stdout.strip().splitlines()[-1])


if __name__ == "__main__":
    r = main()
    print(f"write {r['vicdata_write_fps']} vs LeRobot {r['lerobot_write_fps']} frames/s "
          f"({r['write_vs_lerobot']}x) | read from the files {r['vicdata_read_fps']} vs {r['lerobot_read_fps']} "
          f"frames/s ({r['read_vs_lerobot']}x; first open {r['vicdata_first_read_fps']} vs "
          f"{r['lerobot_first_read_fps']}, {r['first_read_vs_lerobot']}x) | generate {r['generate_fps']} vs stepper {r['stepper_fps']} frames/s "
          f"({r['generate_vs_stepper']}x)")
    print(f"open {r['big_frames']} frames + one minibatch: {r['open_rss_mb_per_million_frames']} MB private RSS per "
          f"million frames ({r['open_s']} s; first open, converting: {r['first_open_rss_mb_per_million_frames']} MB/M, "
          f"{r['first_open_s']} s); mapped file pages {r['open_rss_file_mb_per_million_frames']} MB/M; opening "
          f"alone {r['open_only_rss_mb_per_million_frames']} MB/M")
    print(json.dumps(r))
