"""BC vs BC + PPO vs direct RL at an equal budget (issue 5; the study's comparison).

Equal environment-step budgets, fixed seeds, the training surfaces; returns are means over the
same fixed evaluation episodes. Starts from the shipped BC student
(``models/bc-rough-all``). Prints one JSON object as its last line.
"""
from __future__ import annotations

import json
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")

from vicdata.learn.finetune import FinetuneConfig, evaluate, evaluation_episodes, finetune, training_sim  # noqa: E402
from vicdata.learn.student import Student  # noqa: E402
from vicdata.surfaces import load_surfaces  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main(steps: int = 30_000, eval_every: int = 6_000, eval_episodes: int = 6, surfaces: str = "train-flat+train-step+train-rock") -> dict:
    bc_dir = ROOT / "models" / "bc-rough-all"
    tmp = Path(tempfile.mkdtemp(prefix="vicdata-ft-"))
    student = Student.from_pretrained(bc_dir)
    sim = training_sim(student, FinetuneConfig(policy=str(bc_dir)))    # the simulator fine-tuning runs in
    surfs = load_surfaces(surfaces)
    picks, seeds = evaluation_episodes(surfs, eval_episodes)       # the same episodes as finetune's
    bc = evaluate(student, picks, seeds, sim)
    t0 = time.perf_counter()
    tuned = finetune(FinetuneConfig(policy=str(bc_dir), surfaces=surfaces, steps=steps), tmp / "bc_ppo",
                     eval_every=eval_every, eval_episodes=eval_episodes, progress=False)
    ft_time = time.perf_counter() - t0
    curve = json.loads((tmp / "bc_ppo" / "metrics.json").read_text())["evaluations"]
    scratch = finetune(FinetuneConfig(policy=str(bc_dir), surfaces=surfaces, steps=steps, from_scratch=True),
                       tmp / "scratch", eval_every=0, progress=False)
    out = {
        "env_steps": steps, "surfaces": surfaces, "eval_episodes": eval_episodes,
        "bc_return": round(bc["return"], 2),
        "bc_ppo_return": round(evaluate(tuned, picks, seeds, sim)["return"], 2),
        "scratch_return": round(evaluate(scratch, picks, seeds, sim)["return"], 2),
        "min_return_during_finetune": round(min(c["return"] for c in curve), 2),
        "finetune_curve": [(c["timesteps"], round(c["return"], 2)) for c in curve],
        "finetune_seconds": round(ft_time, 1),
    }
    return out


if __name__ == "__main__":
    steps = int(sys.argv[1]) if len(sys.argv) > 1 else 30_000
    r = main(steps)
    print(f"budget {r['env_steps']} env steps: BC {r['bc_return']} | BC+PPO {r['bc_ppo_return']} | "
          f"scratch {r['scratch_return']} | min during fine-tuning {r['min_return_during_finetune']}")
    print(json.dumps(r))
