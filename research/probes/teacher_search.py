"""Search the handcrafted teacher's parameters on the training suites.

Cross-entropy method over the parameters of :class:`vicdata.policies.HandcraftedTeacher`; the
whole population runs as one batch of the batched stepper (a teacher whose parameters are
arrays acts row by row). Only training surfaces are used (train-flat, train-step, train-rock;
never a held-out suite). The score of a candidate on a family is its return's relative margin
over the best of the nine grid constants on the same episodes, minus 0.3 where some grid
constant dominates it in (position RMSE, attitude RMSE, time out of contact); a candidate's
score is the worst family's plus a tenth of the mean. Every episode draws a friction factor
(``randomisation.friction_rel``, default +-20 %), so the friction schedule is fitted to a
continuum of frictions rather than to the training suites' six exact values (fitted to those,
it was worse than a constant between them). Prints each generation and, as its last line, JSON
with the best parameters and their per-family margins.

    python research/probes/teacher_search.py [GENERATIONS] [POPULATION] [FRICTION_REL]
"""
from __future__ import annotations

import json
import sys
import time

import numpy as np

from vicdata.config import SimConfig
from vicdata.policies import HandcraftedTeacher
from vicdata.sim.batched import run_batch
from vicdata.surfaces import load_surfaces

FAMILIES = ("train-flat", "train-step", "train-rock")
EPISODES = 8
MU_KNOTS = (0.1, 0.4, 0.7)
SPACE = {  # name: (low, high)
    "kl1": (0, 0.6), "kl2": (0, 0.6), "kl3": (0, 0.6), "ka1": (0, 1), "ka2": (0, 1), "ka3": (0, 1),
    "k_l_rough": (0, 1), "rough_scale": (0.001, 0.02), "k_l_free": (0, 1), "k_a_free": (0, 1),
    "k_l_recede": (0, 1), "recede": (0.001, 0.02), "step_rise": (0.002, 0.02), "k_a_step": (0, 1),
}
GRID = [(kl, ka) for kl in (0.0, 0.5, 1.0) for ka in (0.0, 0.5, 1.0)]


def teacher_from(params: dict) -> HandcraftedTeacher:
    p = dict(params)
    kl = tuple(p.pop(k) for k in ("kl1", "kl2", "kl3"))
    ka = tuple(p.pop(k) for k in ("ka1", "ka2", "ka3"))
    return HandcraftedTeacher(mu_knots=MU_KNOTS, k_l_knots=kl, k_a_knots=ka, **p)


def episodes():
    surfaces, seeds, family = [], [], []
    for f, name in enumerate(FAMILIES):
        walls = load_surfaces(name)
        for e in range(EPISODES):
            surfaces.append(walls[(2 * e + 1) % len(walls)])
            seeds.append(5000 + 17 * f + e)
            family.append(f)
    return surfaces, seeds, np.array(family)


def record(batch, obs, action, terms):
    return {"t": obs["time"][:, 0].copy(), "att": (obs["attitude_error"] ** 2).sum(-1),
            "pos": (obs["position_error"][:, 1:] ** 2).sum(-1), "gap": obs["privileged_gap"][:, 0].copy(),
            "reward": terms["reward"].copy()}


def scores(results, sim: SimConfig, family: np.ndarray, n_candidates: int):
    """Per candidate and family: mean return and mean (pos RMSE, att RMSE, out of contact)."""
    contact = sim.task.hover_s + sim.task.approach_s
    n = len(family)
    R = np.zeros((n_candidates, len(FAMILIES)))
    M = np.zeros((n_candidates, len(FAMILIES), 3))
    for i, r in enumerate(results):
        s = r.steps
        slide = s["t"] >= sim.task.slide_start_s
        ret = s["reward"].sum() - (1e4 if r.terminated else 0.0)
        m = [np.sqrt(s["pos"][slide].mean()), np.degrees(np.sqrt(s["att"][slide].mean())),
             ((s["gap"] > sim.contact.in_contact_gap) & (s["t"] >= contact)).sum() * sim.task.control_dt]
        c, f = divmod(i, n)
        R[c, family[f]] += ret / EPISODES
        M[c, family[f]] += np.array(m) / EPISODES
    return R, M


def main(generations: int = 10, population: int = 16, friction_rel: float = 0.2, seed: int = 0) -> dict:
    sim = SimConfig().replace(randomisation=dict(friction_rel=friction_rel))
    surfaces, seeds, family = episodes()
    n = len(surfaces)
    base = run_batch(surfaces * len(GRID), seeds * len(GRID),
                     HandcraftedTeacher(mu_knots=MU_KNOTS, k_l_knots=tuple(np.repeat([g[0] for g in GRID], n) for _ in range(3)),
                                        k_a_knots=tuple(np.repeat([g[1] for g in GRID], n) for _ in range(3)),
                                        k_l_free=np.repeat([g[0] for g in GRID], n), k_a_free=np.repeat([g[1] for g in GRID], n),
                                        k_l_recede=0.0, recede=1.0, step_rise=1.0,
                                        k_a_step=np.repeat([g[1] for g in GRID], n)),
                     sim, record=record)
    gR, gM = scores(base, sim, family, len(GRID))
    best_grid = gR.max(0)
    print("best grid return per family:", dict(zip(FAMILIES, best_grid.round(1))), flush=True)
    names = list(SPACE)
    lo, hi = np.array([SPACE[k][0] for k in names]), np.array([SPACE[k][1] for k in names])
    d = HandcraftedTeacher()
    start = {"kl1": d.k_l_knots[0], "kl2": d.k_l_knots[1], "kl3": d.k_l_knots[2], "ka1": d.k_a_knots[0],
             "ka2": d.k_a_knots[1], "ka3": d.k_a_knots[2], **{k: getattr(d, k) for k in names if hasattr(d, k)}}
    mean = np.clip((np.array([start[k] for k in names]) - lo) / (hi - lo), 0, 1)
    std = np.full(len(names), 0.2)
    rng = np.random.default_rng(seed)
    best = {"score": -np.inf}
    for g in range(generations):
        U = np.clip(mean + std * rng.standard_normal((population, len(names))), 0, 1)
        U[0] = mean
        X = lo + U * (hi - lo)
        t0 = time.perf_counter()
        params = {k: np.repeat(X[:, j], n) for j, k in enumerate(names)}
        R, M = scores(run_batch(surfaces * population, seeds * population, teacher_from(params), sim, record=record),
                      sim, family, population)
        rel = (R - best_grid) / np.abs(best_grid)
        dominated = np.array([[((gM[:, f] <= M[c, f]).all(1) & (gM[:, f] < M[c, f]).any(1)).any()
                               for f in range(len(FAMILIES))] for c in range(population)])
        score = (rel - 0.3 * dominated).min(1) + 0.1 * rel.mean(1)
        order = np.argsort(-score)
        elite = U[order[: population // 4]]
        mean, std = elite.mean(0), np.maximum(elite.std(0), 0.04)
        b = order[0]
        if score[b] > best["score"]:
            best = {"score": float(score[b]), "params": {k: round(float(v), 4) for k, v in zip(names, X[b])},
                    "margin": dict(zip(FAMILIES, rel[b].round(3).tolist())), "return": dict(zip(FAMILIES, R[b].round(1).tolist())),
                    "dominated": dict(zip(FAMILIES, dominated[b].tolist()))}
        print(f"generation {g}: {time.perf_counter() - t0:.0f} s, best score {score[b]:.3f}, margins {rel[b].round(3)}, "
              f"dominated {dominated[b].astype(int)}", flush=True)
    return best


if __name__ == "__main__":
    args = [int(a) for a in sys.argv[1:3]] + [float(a) for a in sys.argv[3:4]]
    result = main(*args)
    print(json.dumps(result))
