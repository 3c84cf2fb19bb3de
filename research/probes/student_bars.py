"""The student bars on the validation families: which ones a model would fail.

    VICDATA_VAL_CACHE=val.parquet VICDATA_VAL_FAMILIES=val-flat,val-flat-hi,val-step,val-step-down,val-rock \
        python research/probes/teacher_validation.py 16 teacher MODEL ...      # fills the cache
    python research/probes/student_bars.py val.parquet MODEL ...

Reads the episodes ``research/probes/teacher_validation.py`` cached (16 walls per family, the nine
constants, the teacher and each model) and checks, per family, the held-out acceptance bars
with validation walls in place of the held-out ones: high-friction tilt <= 0.7x constant
mid/mid; dominated by no constant in (position RMSE, attitude RMSE, contact lost); on flat
families a return tied or better against every constant and — stricter — dominated by none in
(position RMSE, attitude RMSE) alone (on validation flat walls the constants lose contact at the
breakaway, which hides a lean that the held-out flat walls show); elsewhere a return above every
constant (paired interval above zero); everywhere contact lost <= 1.2x the teacher's + 0.05 s.
Episodes scored with other reward weights than today's are left out, as in teacher_validation.
"""
from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from vicdata.evaluation.metrics import TRACKING
from vicdata.evaluation.paired import dominated_by, paired

sys.path.insert(0, str(Path(__file__).parent))
from teacher_validation import CONSTS, REWARD_KEY  # noqa: E402


def bars(table: pd.DataFrame, model: str) -> dict[str, list[str]]:
    """{family: [failed bar, ...]} of ``model`` over the families it was run on."""
    out = {}
    for fam, s in table.groupby("surface_family"):
        if model not in set(s.policy):
            continue
        missing = [p for p in ["teacher", *CONSTS] if p not in set(s.policy)]
        if missing:
            raise SystemExit(f"{fam}: the cache lacks {missing}; run research/probes/teacher_validation.py on it first")
        fails = []
        tilt = s[s.policy == model].high_friction_pitch_deg.mean() / s[s.policy == "const mid mid"].high_friction_pitch_deg.mean()
        closest = min(CONSTS, key=lambda c: paired(s, model, c, "reward").mean)
        d = paired(s, model, closest, "reward")
        lost = s[s.policy == model].contact_loss_s.mean()
        bar = 1.2 * s[s.policy == "teacher"].contact_loss_s.mean() + 0.05
        if tilt > 0.7:
            fails.append(f"tilt {tilt:.2f}x mid/mid")
        if dom := dominated_by(s, model, TRACKING, CONSTS):
            fails.append(f"dominated by {', '.join(dom)}")
        if fam.startswith("val-flat"):
            if d.sign() < 0:
                fails.append(f"return lower than {closest} ({d.text()})")
            if dom := dominated_by(s, model, TRACKING[:2], CONSTS):
                fails.append(f"dominated in position and attitude RMSE by {', '.join(dom)}")
        elif d.sign() <= 0:
            fails.append(f"return not above {closest} ({d.text()})")
        if lost > bar:
            fails.append(f"contact lost {lost:.3f} s > {bar:.3f} s")
        out[fam] = fails
    if not out:
        raise SystemExit(f"{model}: not in the cache (its policy name is the path it was run with)")
    return out


def main(cache: str, models: list[str]) -> dict:
    t = pd.read_parquet(cache)
    t = t[(t.episode < 16) & (t.get("reward_cfg", pd.Series(REWARD_KEY, index=t.index)) == REWARD_KEY)]
    res = {}
    for m in models:
        res[m] = bars(t, m)
        n = sum(len(v) for v in res[m].values())
        print(f"{m}: {n} bar(s) failed")
        for fam, fails in res[m].items():
            print(f"  {fam}: {'; '.join(fails) if fails else 'all met'}")
    return res


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2:])
