"""The study's (g): LeRobot's own policies (ACT, diffusion) trained by ``lerobot-train`` on the
teacher data the MLP student learned from, evaluated in vicdata's closed loop.

The training copy is the study's BC dataset featurized with the MLP's pipeline
(``observation.state`` = the student's inputs), slim (only what the policies read: LeRobot's
loader reads every column of every sampled frame) and holding only the train and validation
episodes the MLP fitted and early-stopped on: LeRobot 0.4's ``--dataset.episodes`` filter
mis-indexes with the delta timestamps ACT and diffusion use (huggingface/lerobot#1701, #2610),
so the episodes are selected by the copy instead.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from vicdata import documents
from vicdata.errors import VicdataError
from vicdata.data.featurize import featurize
from vicdata.data.load import check_complete
from vicdata.features.pipeline import FeaturePipeline
import shutil
import re
import torch
from vicdata.policies.factory import parse_policy
from vicdata.rollout import run_episode
from vicdata.surfaces import load_surfaces
from vicdata.control.reward import TERMS
from vicdata.sim.batched import run_batch
from vicdata.generate import episode_seed

LEROBOT_ARGS = {
    "act": ["--policy.type=act", "--policy.chunk_size=20", "--policy.n_action_steps=10", "--policy.dim_model=128",
            "--policy.n_heads=4", "--policy.dim_feedforward=512", "--policy.n_encoder_layers=2",
            "--policy.n_decoder_layers=1", "--policy.optimizer_lr=1e-4"],
    "diffusion": ["--policy.type=diffusion", "--policy.down_dims=[64,128,256]", "--policy.horizon=16",
                  "--policy.n_obs_steps=2", "--policy.n_action_steps=8", "--policy.diffusion_step_embed_dim=64",
                  "--policy.noise_scheduler_type=DDIM", "--policy.num_inference_steps=10"],
}
"""CPU-sized configurations (2 cores, no GPU). ACT: a 2-layer encoder / 1-layer decoder
transformer of width 128 with its VAE, chunks of 20 actions (0.2 s) of which 10 are executed
before it predicts again, learning rate 1e-4 (LeRobot's 1e-5 is meant for 100 k steps).
Diffusion: a 1-D conditional U-Net of widths 64/128/256 on 2 observation steps, horizon 16,
8 actions executed per prediction, DDIM with 10 denoising steps at inference. Everything else
is LeRobot 0.4's default."""

LABELS = {"act": "ACT (LeRobot)", "diffusion": "diffusion (LeRobot)"}


def training_copy(dataset: str | Path, features: str, out: Path) -> Path:
    """The slim train + validation copy of ``dataset`` with ``features`` as ``observation.state``
    (made once; reused when complete)."""

    try:
        check_complete(out)
        return out
    except VicdataError:
        pass
    fps = check_complete(Path(dataset))["fps"]
    return featurize(dataset, FeaturePipeline.from_arg(features, fps=fps), out, overwrite=True, slim=True,
                     splits=("train", "validation"))


def command(kind: str, data: Path, output_dir: Path, steps: int, batch_size: int, seed: int) -> list[str]:
    """The ``lerobot-train`` command line of one policy (offline, CPU, no logging service)."""
    if kind not in LEROBOT_ARGS:
        raise VicdataError(f"study: LeRobot policy {kind!r} has no CPU configuration here "
                           f"(known: {', '.join(LEROBOT_ARGS)})")
    return [sys.executable, "-m", "lerobot.scripts.lerobot_train", f"--dataset.repo_id=local/{data.name}",
            f"--dataset.root={data}", *LEROBOT_ARGS[kind], "--policy.device=cpu", "--policy.push_to_hub=false",
            f"--steps={steps}", f"--batch_size={batch_size}", "--num_workers=0", f"--save_freq={steps}",
            "--log_freq=100", f"--seed={seed}", f"--output_dir={output_dir}", "--wandb.enable=false"]


def checkpoint(run_dir: Path, steps: int) -> Path:
    return run_dir / "checkpoints" / f"{steps:06d}" / "pretrained_model"


def train_all(kinds, data: Path, work: Path, steps: int, batch_size: int, seed: int, parallel: int,
              say) -> dict[str, tuple[Path, float]]:
    """Train every policy of ``kinds`` not trained yet with the same command (``parallel`` at a
    time, one torch thread each); returns ``{kind: (checkpoint, training wall time [s])}``.

    A run trains in ``work/.KIND.partial`` and is moved to ``work/KIND`` only when its
    checkpoint is written; its command is kept beside it (``command.json``) and a later run
    reuses it only if the command is the same."""

    out: dict[str, tuple[Path, float]] = {}
    todo = []
    for kind in kinds:
        run_dir = work / kind
        cmd = command(kind, data, run_dir, steps, batch_size, seed)
        try:
            done = documents.load_mapping(run_dir / "command.json")
        except VicdataError:
            done = None
        if done and done.get("args") == cmd[1:] and isinstance(done.get("seconds"), (int, float)) \
                and (checkpoint(run_dir, steps) / "model.safetensors").is_file():
            out[kind] = (checkpoint(run_dir, steps), float(done["seconds"]))
            say(f"LeRobot {kind} reused from {run_dir} ({done['seconds']:.0f} s)")
        else:
            todo.append((kind, run_dir, cmd))
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    while todo:
        batch, todo = todo[:max(1, parallel)], todo[max(1, parallel):]
        running = []
        for kind, run_dir, cmd in batch:
            partial = run_dir.with_name(f".{kind}.partial")
            shutil.rmtree(partial, ignore_errors=True)
            partial.parent.mkdir(parents=True, exist_ok=True)
            log = open(run_dir.with_name(f"{kind}.log"), "w")
            args = [a if not a.startswith("--output_dir=") else f"--output_dir={partial}" for a in cmd]
            running.append((kind, run_dir, cmd, partial, log, time.perf_counter(),
                            subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT, env=env)))
            say(f"LeRobot {kind}: training ({steps} steps, batch {batch_size}) -> {run_dir} (log {log.name})")
        try:
            for kind, run_dir, cmd, partial, log, t0, proc in running:
                rc = proc.wait()
                seconds = time.perf_counter() - t0
                log.close()
                if rc != 0 or not (checkpoint(partial, steps) / "model.safetensors").is_file():
                    tail = Path(log.name).read_text(errors="replace").replace("\r", "\n").strip().splitlines()[-1:]
                    raise VicdataError(f"study: lerobot-train {kind} failed (exit {rc}; {log.name}: "
                                       f"{tail[0] if tail else 'empty'})")
                shutil.rmtree(run_dir, ignore_errors=True)
                partial.rename(run_dir)
                (run_dir / "command.json").write_text(json.dumps({"args": cmd[1:], "seconds": round(seconds, 1)}))
                out[kind] = (checkpoint(run_dir, steps), seconds)
                say(f"LeRobot {kind}: {seconds:.0f} s")
        finally:
            for *_, proc in running:
                if proc.poll() is None:
                    proc.kill()
    return {k: out[k] for k in kinds}


def seconds_per_update(log: Path) -> float | None:
    """Median wall time of one update (LeRobot's own ``updt_s`` + ``data_s`` per logged interval)
    in a ``lerobot-train`` log: the pace of training, robust to a while of CPU shared with other jobs."""

    try:
        text = Path(log).read_text(errors="replace")
    except OSError:
        return None
    pace = [float(u) + float(d) for u, d in re.findall(r"updt_s:([0-9.]+) data_s:([0-9.]+)", text)]
    return float(np.median(pace)) if pace else None


class _Timed:
    """A policy whose ``act`` calls are timed."""

    def __init__(self, policy):
        self.policy, self.name, self.times = policy, policy.name, []

    def act(self, observation):
        t0 = time.perf_counter()
        action = self.policy.act(observation)
        self.times.append(time.perf_counter() - t0)
        return action


def step_times(spec: str, surface: str = "heldout-flat", seed: int = 0) -> dict:
    """Inference time of one control step (``policy.act`` at batch 1, one torch thread) over a
    whole closed-loop episode on ``surface``'s first wall: mean, p99 and max [ms] (action-chunking
    policies predict on some steps and pop a queue on the others: the max is a prediction)."""


    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        timed = _Timed(parse_policy(spec))
        run_episode(timed, load_surfaces(surface), seed)
    finally:
        torch.set_num_threads(threads)
    ms = np.asarray(timed.times[10:]) * 1e3                # after the first calls (lazy initialisation)
    return {"mean_ms": float(ms.mean()), "p99_ms": float(np.percentile(ms, 99)), "max_ms": float(ms.max()),
            "steps": int(len(ms))}


def return_by_term(specs: dict[str, str], suites, episodes: int, seed: int = 0) -> dict:
    """``{label: {suite: {term: mean per-episode sum}}}`` of the reward's terms over the first
    ``episodes`` episodes of each suite (the walls and seeds the evaluation gives them): where a
    return is lost."""


    seeds = [episode_seed(seed, e) for e in range(episodes)]   # the evaluation's
    out: dict = {}
    for label, spec in specs.items():
        policy = parse_policy(spec)
        for suite in suites:
            walls = load_surfaces(suite)
            res = run_batch([walls[e % len(walls)] for e in range(episodes)], seeds, policy, nthread=1)
            out.setdefault(label, {})[suite] = {t: float(np.mean([r.steps[t].sum() for r in res])) for t in TERMS}
    return out
