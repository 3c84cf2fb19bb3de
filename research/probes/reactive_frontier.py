"""What the teacher's look-ahead is worth on rock: the contact-tilt curves of the teacher's rule
without the part that sees the ground falling away ahead (validation walls only;
research/look-ahead-on-rock.md).

    python research/probes/reactive_frontier.py [--plot PNG] [--cache PARQUET] [FAMILY] [N_WALLS] [MODEL ...]
    python research/probes/reactive_frontier.py --plot research/rock-frontier.png val-rock 16 models/bc-force-all

Flies, on the validation walls of FAMILY (those of ``research/probes/teacher_validation.py``, episode
seeds 7000+): the teacher; the teacher without its recede rule (``recede`` out of reach: the rule
stiffens before the ground within 5 cm ahead falls away, which no deployable input shows) at four
rough-ground force floors — buying contact on rock by pressing harder everywhere there; the
teacher fed, in place of the ground ahead, the ground it has already traced (``Hindsight``:
backward differences over the look-ahead distances, mirrored ahead; its roughness and step checks
read the traced ground too), at the same floors; the teacher without the recede rule with a floor
per friction knot (``FLOORS_MU_N``: hard where friction is low); constant mid/mid (the tilt
reference); and any model directories given. Prints contact lost, contact losses, high-friction
tilt as a multiple of mid/mid's and the return per policy, the student bars on this family
(contact <= 1.2x the teacher's + 0.05 s, tilt <= 0.7x mid/mid), and, for each rule, the contact it
loses at the tilt bar and the tilt it needs at the contact bar (interpolated between its two
floors around the bar). ``--cache`` adds, as small points, every other model in a
``teacher_validation.py`` cache flown on the first N_WALLS walls of FAMILY (tilt against the
cache's own mid/mid). The rules without the recede rule still read the true friction and the
roughness and steps ahead: they are hand-made rules, not a bound on every policy that does not
see the ground ahead.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).parent))
from teacher_validation import episodes, policy  # noqa: E402

from vicdata.policies.teacher import HandcraftedTeacher  # noqa: E402
from vicdata.sim.walls import LOOKAHEAD  # noqa: E402

FLOORS_N = (2.7, 4.0, 5.5, 7.0)
"""Rough-ground force floors of the reactive rules (2.7 N: the teacher's own)."""
FLOORS_MU_N = ((7.0, 4.0, 2.7), (8.0, 5.0, 3.0), (7.0, 4.0, 4.0), (7.0, 5.5, 4.0), (10.0, 5.5, 4.0), (8.0, 6.0, 4.0),
               (8.5, 7.0, 5.5))
"""Rough-ground floors per friction knot (mu 0.1 / 0.4 / 0.7) of the third reactive rule: press
hard where friction is low and pressing costs little tilt (the friction torque is mu F_perp l)."""
NO_LOOKAHEAD = 1.0
"""A ``recede`` threshold [m] no ground within 5 cm reaches: the look-ahead rule never fires."""


class Hindsight:
    """``inner`` fed, in place of the ground ahead (``privileged_heights`` at LOOKAHEAD), the ground
    it has traced behind the tip mirrored ahead: h(s + d) - h(s) := h(s) - h(s - d), read from
    the look-ahead it saw when the tip was d behind (per episode; restarted when time goes back)."""

    def __init__(self, inner):
        self.inner, self.name = inner, f"{getattr(inner, 'name', 'policy')} on traced ground"
        self._s, self._h, self._t = [], [], None

    def act(self, obs):
        t = float(np.asarray(obs["time"]).reshape(-1)[0])
        if self._t is None or t < self._t:
            self._s, self._h = [], []
        self._t = t
        s = np.asarray(obs["tip_position"], dtype=float)[:, 2].copy()
        h = np.asarray(obs["privileged_heights"], dtype=float)
        self._s.append(s)
        self._h.append(h.copy())
        past_s, past_h = np.array(self._s), np.array(self._h)      # (T, B), (T, B, H)
        rows = np.arange(len(s))
        traced = np.zeros_like(h)
        for j, d in enumerate(LOOKAHEAD):
            if d <= 0.0:
                continue
            behind = past_s <= (s - d)[None, :]                     # periods with the tip >= d back
            last = (behind * np.arange(len(past_s))[:, None]).max(axis=0)
            traced[:, j] = np.where(behind.any(axis=0), past_h[last, rows, j], 0.0)
        return self.inner.act({**obs, "privileged_heights": traced})


def _n(f) -> str:
    return "/".join(f"{x:g}" for x in f) if isinstance(f, tuple) else f"{f:g}"


RULES = {
    "no recede rule": (lambda f: HandcraftedTeacher(recede=NO_LOOKAHEAD, hold_force_rough_n=f), FLOORS_N),
    "traced ground": (lambda f: Hindsight(HandcraftedTeacher(hold_force_rough_n=f)), FLOORS_N),
    "no recede rule, floor by friction": (lambda f: HandcraftedTeacher(recede=NO_LOOKAHEAD, hold_force_rough_n=f),
                                         FLOORS_MU_N),
}
"""The reactive rules: how each is built from a floor, and the floors it is flown at."""


def label(rule: str, f) -> str:
    return f"{rule}, rough floor {_n(f)} N"


def frontier(family: str, n: int, models: list[str]) -> pd.DataFrame:
    flown = [("teacher", HandcraftedTeacher())]
    flown += [(label(rule, f), make(f)) for rule, (make, floors) in RULES.items() for f in floors]
    flown += [("const mid mid", policy("const mid mid"))]
    flown += [(m, policy(m)) for m in models]
    rows = []
    for name, pol in flown:
        rows += episodes(pol, family, n, name)
    t = pd.DataFrame(rows)
    return per_policy(t, t.loc[t["policy"] == "const mid mid", "high_friction_pitch_deg"].mean())


def per_policy(t: pd.DataFrame, mid_mid_tilt: float) -> pd.DataFrame:
    """Mean contact lost, losses, tilt and return per policy (in order), tilt also as a multiple of
    constant mid/mid's."""
    cols = ["contact_loss_s", "contact_losses", "high_friction_pitch_deg", "reward"]
    g = t.groupby("policy", sort=False)[cols].mean()
    g["tilt_x_mid_mid"] = g["high_friction_pitch_deg"] / mid_mid_tilt
    return g


def cached_models(cache: Path, family: str, n: int, shown) -> pd.DataFrame:
    """(contact lost, tilt / mid/mid) of every model directory in the cache flown on ``family``."""
    t = pd.read_parquet(cache)
    t = t[(t["surface_family"] == family) & (t["episode"] < n)]
    mm = t.loc[t["policy"] == "const mid mid", "high_friction_pitch_deg"].mean()
    return per_policy(t[t["policy"].map(lambda p: Path(p).is_dir() and p not in shown)], mm)


def plot(g: pd.DataFrame, bar_c: float, family: str, n: int, path: Path, others: pd.DataFrame | None = None) -> Path:
    """Contact lost against tilt: the three reactive rules as curves over their floors, every other
    policy as a point, the student bars as the box they leave open."""
    from vicdata.plotting import _save, plt
    fig, ax = plt.subplots(figsize=(7, 5))
    for (rule, (_, floors)), style in zip(RULES.items(), ("o-", "s--", "^-.")):
        fl = g.loc[[label(rule, f) for f in floors]].sort_values("tilt_x_mid_mid")
        ax.plot(fl["tilt_x_mid_mid"], fl["contact_loss_s"], style, color="grey", label=f"teacher, {rule}")
        for name, (x, y) in zip(fl.index, fl[["tilt_x_mid_mid", "contact_loss_s"]].to_numpy()):
            ax.annotate(name.rsplit("floor ", 1)[1], (x, y), textcoords="offset points", xytext=(4, 4), fontsize=6)
    for name in g.index:
        if "rough floor" in name or name == "const mid mid":
            continue
        ax.plot(g.loc[name, "tilt_x_mid_mid"], g.loc[name, "contact_loss_s"], "*" if name == "teacher" else "D",
                ms=10 if name == "teacher" else 6, label=Path(name).name)
    if others is not None and len(others):
        ax.plot(others["tilt_x_mid_mid"], others["contact_loss_s"], ".", color="tab:purple", alpha=0.6,
                label=f"{len(others)} other candidate students (cache)")
    ax.axvline(0.7, color="k", lw=0.8, ls=":")
    ax.axhline(bar_c, color="k", lw=0.8, ls=":")
    ax.fill_between([0, 0.7], 0, bar_c, color="green", alpha=0.08, label="student bars met")
    ax.set_xlim(0.3, None)
    ax.set_ylim(0, None)
    ax.set_xlabel("high-friction tilt / constant mid/mid's")
    ax.set_ylabel("contact lost per slide [s]")
    ax.legend(fontsize=7)
    return _save(fig, path, f"{family}, {n} validation walls: what the look-ahead is worth")


def main(family: str = "val-rock", n: int = 16, models: list[str] = (), png: Path | None = None,
         cache: Path | None = None) -> pd.DataFrame:
    g = frontier(family, n, list(models))
    pd.set_option("display.width", 200)
    print(f"== {family}: {n} walls, one episode each")
    print(g.round(3).to_string())
    bar_c = 1.2 * g.loc["teacher", "contact_loss_s"] + 0.05
    print(f"student bars here: contact lost <= {bar_c:.3f} s and tilt <= 0.70x mid/mid")
    for rule, (_, floors) in RULES.items():
        fl = g.loc[[label(rule, f) for f in floors]].sort_values("tilt_x_mid_mid")
        x, y = fl["tilt_x_mid_mid"].to_numpy(), fl["contact_loss_s"].to_numpy()
        if x[0] <= 0.7 <= x[-1] and y.min() <= bar_c <= y.max() and np.all(np.diff(y) < 0):
            print(f"{rule}: at the tilt bar (0.70x) contact lost {np.interp(0.7, x, y):.3f} s, at the contact "
                  f"bar tilt {np.interp(-bar_c, -y, x):.2f}x (interpolated between floors)")
        else:
            print(f"{rule}: its floors do not straddle both bars with contact falling as tilt rises: no interpolation")
    for m in models:
        ok = g.loc[m, "contact_loss_s"] <= bar_c and g.loc[m, "tilt_x_mid_mid"] <= 0.7
        print(f"{m}: contact {g.loc[m, 'contact_loss_s']:.3f} s, tilt {g.loc[m, 'tilt_x_mid_mid']:.2f}x -> "
              f"{'both bars met' if ok else 'not both bars'}")
    others = None
    if cache is not None:
        others = cached_models(cache, family, n, set(models))
        inside = others[(others["contact_loss_s"] <= bar_c) & (others["tilt_x_mid_mid"] <= 0.7)]
        print(f"{len(others)} other models in {cache}: {len(inside)} meet both bars here")
    if png is not None:
        print(f"plot: {plot(g, bar_c, family, n, png, others)}")
    return g


if __name__ == "__main__":
    a = sys.argv[1:]
    opts = {}
    while a[:1] in (["--plot"], ["--cache"]):
        opts[a[0][2:]], a = Path(a[1]), a[2:]
    main(a[0] if a else "val-rock", int(a[1]) if len(a) > 1 else 16, a[2:], opts.get("plot"), opts.get("cache"))
