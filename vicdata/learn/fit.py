"""Fitting a student to teacher-labelled frames: the losses, the MLP's training loop (Adam,
mini-batches, early stopping on the validation loss) and the ridge baseline. Behaviour cloning
(:mod:`vicdata.learn.bc`) fits once, DAgger (:mod:`vicdata.learn.dagger`) refits every round.

``cfg`` is the training config (:class:`vicdata.learn.bc.BCConfig`); only its model, loss and
optimisation fields are read here.
"""
from __future__ import annotations

import numpy as np
import torch

from vicdata.learn.data import Frames
from vicdata.policies.student import MLP, Ridge
from tqdm import tqdm
from sklearn.linear_model import Ridge as SkRidge

LOSSES = ("mse", "l1", "expectile")


def _loss(err: torch.Tensor, kind: str, tau=(0.5, 0.5), weight: torch.Tensor | None = None) -> torch.Tensor:
    """Batch loss of ``err`` = prediction - label (N, 2); ``tau`` (2,) or one per frame (N, 2);
    ``weight`` (N,): each frame's share of the batch mean (None: equal shares)."""
    if kind == "l1":
        per_frame = err.abs().sum(-1)
    elif kind == "expectile":
        t = torch.as_tensor(np.asarray(tau), dtype=err.dtype)
        per_frame = (torch.where(err < 0, 2.0 * t, 2.0 * (1.0 - t)) * err ** 2).sum(-1)
    else:
        per_frame = (err ** 2).sum(-1)
    if weight is None:
        return per_frame.mean()
    return (weight * per_frame).sum() / weight.sum()


def frame_tau(frames: Frames, cfg) -> torch.Tensor:
    """The expectile tau (N, 2) of every frame: ``expectile_flat`` on flat walls,
    ``expectile_rough`` on walls with tilted patches, else ``expectile``."""
    tau = np.tile(np.asarray(cfg.expectile, dtype=np.float32), (len(frames.y), 1))
    if cfg.expectile_flat is not None:
        tau[frames.flat] = np.asarray(cfg.expectile_flat, dtype=np.float32)
    if cfg.expectile_rough is not None:
        tau[frames.rough] = np.asarray(cfg.expectile_rough, dtype=np.float32)
    return torch.as_tensor(tau)


def frame_weight(frames: Frames, cfg) -> torch.Tensor | None:
    """Each frame's weight in the loss (N,): ``flat_weight`` on flat walls, 1 elsewhere; None
    (equal weights, the plain mean) when ``flat_weight`` is 1 or every frame is of one kind of
    wall (a batch's loss is the weighted mean: such a dataset trains exactly as unweighted)."""
    if float(cfg.flat_weight) == 1.0 or frames.flat.all() or not frames.flat.any():
        return None
    w = np.ones(len(frames.y), dtype=np.float32)
    w[frames.flat] = float(cfg.flat_weight)
    return torch.as_tensor(w)


def fit_mlp(train: Frames, val: Frames, cfg, progress: bool = True,
            towers: list[list[int]] | None = None) -> tuple[MLP, list[dict]]:
    """The study's MLP fitted to ``train`` (inputs normalised by its statistics), early-stopped on
    ``val``: the best validation epoch's weights and the learning curve (one row per epoch).
    ``towers``: one tower per gain over these input columns (:class:`MLP`)."""
    torch.manual_seed(cfg.seed)
    gen = torch.Generator().manual_seed(cfg.seed)
    model = MLP(train.x.shape[1], tuple(int(h) for h in cfg.hidden), towers=towers)
    model.mean.copy_(torch.as_tensor(train.x.mean(0), dtype=torch.float32))
    model.std.copy_(torch.as_tensor(np.maximum(train.x.std(0), 1e-6), dtype=torch.float32))
    opt = torch.optim.Adam(model.parameters(), lr=cfg.lr)
    xt, yt = torch.as_tensor(train.x, dtype=torch.float32), torch.as_tensor(train.y, dtype=torch.float32)
    xv, yv = torch.as_tensor(val.x, dtype=torch.float32), torch.as_tensor(val.y, dtype=torch.float32)
    tt, tv = frame_tau(train, cfg), frame_tau(val, cfg)
    wt, wv = frame_weight(train, cfg), frame_weight(val, cfg)
    best, best_state, since, curve = np.inf, None, 0, []
    bar = tqdm(range(cfg.epochs), desc="train-bc", unit="epoch", disable=not progress)
    for epoch in bar:
        model.train()
        perm = torch.randperm(len(xt), generator=gen)
        total = 0.0
        for k in range(0, len(xt), cfg.batch_size):
            idx = perm[k:k + cfg.batch_size]
            loss = _loss(model(xt[idx]) - yt[idx], cfg.loss, tt[idx], None if wt is None else wt[idx])
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += float(loss.detach()) * len(idx)
        model.eval()
        with torch.no_grad():
            val_loss = float(_loss(model(xv) - yv, cfg.loss, tv, wv))
        curve.append({"epoch": epoch + 1, "train_loss": total / len(xt), "val_loss": val_loss})
        bar.set_postfix(train=f"{total / len(xt):.4f}", val=f"{val_loss:.4f}")
        if val_loss < best - 1e-7:
            best, since = val_loss, 0
            best_state = {k: v.clone() for k, v in model.state_dict().items()}
        else:
            since += 1
            if since >= cfg.patience:
                break
    model.load_state_dict(best_state)
    return model.eval(), curve


def fit_ridge(train: Frames, cfg) -> Ridge:
    """The linear baseline: scikit-learn's ridge regression on normalised inputs, as a torch
    module (no pickle)."""
    mean, std = train.x.mean(0), np.maximum(train.x.std(0), 1e-6)
    sk = SkRidge(alpha=1.0, random_state=cfg.seed).fit((train.x - mean) / std, train.y)
    model = Ridge(train.x.shape[1])
    model.weight.copy_(torch.as_tensor(sk.coef_, dtype=torch.float32))
    model.bias.copy_(torch.as_tensor(sk.intercept_, dtype=torch.float32))
    model.mean.copy_(torch.as_tensor(mean, dtype=torch.float32))
    model.std.copy_(torch.as_tensor(std, dtype=torch.float32))
    return model.eval()


def fit(train: Frames, val: Frames, cfg, progress: bool = True, towers: list[list[int]] | None = None):
    """The model ``cfg.model`` fitted to ``train``: the module and its learning curve (empty for
    the ridge baseline); ``towers`` as in :func:`fit_mlp`."""
    if cfg.model == "mlp":
        return fit_mlp(train, val, cfg, progress, towers)
    return fit_ridge(train, cfg), []
