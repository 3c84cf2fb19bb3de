"""``STUDY.md`` from the study's per-episode tables: every sentence is generated from numbers.

Every comparison of two controllers is paired (same wall, same episode seed): the mean
per-episode difference with its 95 % interval, and the words follow from it — "tied" wherever
the interval holds zero (:mod:`vicdata.evaluation.paired`). Budgets are stated in simulator
steps for every side of a comparison.

One function per section of the page returns its lines (``intro_section``, ``tilt_section`` (a),
``rock_section`` (b), ``preview_section``, ``finetune_section`` and ``rl_teacher_section`` (c),
``lowpass_section`` (d), ``flight_section`` (e), ``families_section`` (f), ``lerobot_section``
(g), ``log_section``), drawing its figure where it has one; :func:`write_study` puts them in
order. Which student (a) and (b) show, and the sentence of (c) that says why, come from the
shipping rule (:mod:`vicdata.study.shipping`).
"""
from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pandas as pd

from vicdata.evaluation.criterion import MID_MID, Criterion, best_feasible, criterion, feasible
from vicdata.evaluation.criterion import markdown as criterion_markdown
from vicdata.evaluation.criterion import return_markdown
from vicdata.evaluation.metrics import CONTACT_FLOOR_N, TRACKING
from vicdata.evaluation.paired import dominated_by, paired, return_sentence, verdict
from vicdata.evaluation.selection import REACTIVE, gap_markdown, preview_gap
from vicdata.study import figures
from vicdata.study.config import FAMILIES, FLIGHT_LIKE, HELDOUT, lowpass_twin, seed_label, twin_label
from vicdata.study.shipping import shipping_decision

FMT = {"position_rmse_m": "{:.4f}", "attitude_rmse_deg": "{:.2f}", "high_friction_pitch_deg": "{:.2f}",
       "out_of_contact_s": "{:.3f}", "contact_loss_s": "{:.3f}", "contact_losses": "{:.1f}",
       "pitch_rate_rms_dps": "{:.1f}", "reward": "{:.1f}", "gain_smoothness": "{:.3f}", "unstable": "{:.2f}"}
KEYS = ["reward", "position_rmse_m", "attitude_rmse_deg", "high_friction_pitch_deg", "contact_loss_s",
        "contact_losses", "pitch_rate_rms_dps", "gain_smoothness", "unstable"]
MID = MID_MID


def _means(table: pd.DataFrame, cols) -> pd.DataFrame:
    return table.groupby(["surface_family", "controller"], sort=False)[list(cols)].mean()


NOT_PAIRED = "*Means over the episodes, not paired; the paired differences are in the lines below the table.*"
"""The caption under every table of means (the paired tables say so in their header)."""


def _md(df: pd.DataFrame, fmt: dict) -> str:
    """A table of means, with its caption (:data:`NOT_PAIRED`)."""
    cols = list(df.columns)
    lines = ["| " + " | ".join([df.index.name or ""] + cols) + " |", "|---" * (len(cols) + 1) + "|"]
    for idx, row in df.iterrows():
        cells = [v if isinstance(v, str) else fmt.get(c, "{:.3g}").format(v) for c, v in row.items()]
        lines.append("| " + " | ".join([str(idx)] + cells) + " |")
    return "\n".join(lines + ["", NOT_PAIRED])


def claim(table: pd.DataFrame, a: str, b: str, metric: str, higher_is_better: bool, words=("better", "worse")) -> str:
    """'a − b: +x ± h (paired, n = N): better|worse|tied' for one suite's rows."""
    d = paired(table, a, b, metric, by="controller")
    if d.n == 0:
        return f"{a} − {b}: no paired episodes"
    return f"{a} − {b}: {d.text()} → **{verdict(d, higher_is_better, *words)}**"


def _suite(table: pd.DataFrame, fam: str) -> pd.DataFrame:
    return table[table["surface_family"] == fam]


def _budget_text(budget: dict, who: str) -> str:
    b = budget.get(who) or {}
    lab, rl = b.get("labelled"), b.get("rl_steps", 0)
    lab_t = f"{lab:,}" if lab is not None else "unknown"
    total = f"{lab + rl:,}" if lab is not None else "unknown"
    return f"{lab_t} teacher-labelled + {rl:,} RL = {total} simulator steps"


def write_study(main, flight, curves, cfg, figs: Path, out: Path, budget: dict, minutes: float,
                log: list[str], validation: pd.DataFrame | None = None, lerobot=None) -> str:
    """``STUDY.md``'s text from the study's tables (``main``: the held-out evaluation,
    ``flight``: the one on the flight-like model, ``validation``: the teachers on validation
    walls, ``lerobot``: (g)'s evaluation and the facts of its trainings), with its figures
    written to ``figs`` (linked relative to ``out``): one section after the other."""
    figs.mkdir(parents=True, exist_ok=True)
    rel = lambda p: Path(p).relative_to(out).as_posix()  # noqa: E731
    controllers = list(dict.fromkeys(main["controller"]))
    consts = [c for c in controllers if c.startswith("const")]
    tuned = next((c for c in controllers if c.startswith("BC + PPO")), "BC + PPO")
    ships, rule_sentence = shipping_decision(main, tuned, "BC", HELDOUT)
    learned = tuned if ships else "BC"            # (a) and (b) show the student that ships
    lines = (intro_section(cfg, tuned, learned, minutes)
             + criterion_section(main, learned, cfg)
             + tilt_section(main, learned, consts, figs, rel)
             + rock_section(main, learned, consts, figs, rel)
             + preview_section(main, learned)
             + finetune_section(main, curves, budget, cfg, tuned, rule_sentence, figs, rel)
             + rl_teacher_section(controllers, validation)
             + lowpass_section(main, cfg, figs, rel)
             + flight_section(flight, cfg, figs, rel)
             + families_section(main, figs, rel))
    if lerobot is not None:                      # (g) has always been followed by one more blank line
        lines += lerobot_section(pd.concat([main, lerobot[0]], ignore_index=True), lerobot[1], cfg, figs, rel) + [""]
    return "\n".join(lines + log_section(log))


def intro_section(cfg, tuned: str, learned: str, minutes: float) -> list[str]:
    """The title, the command that regenerates the page, the run's configuration and how every
    comparison is made."""
    return ["# The study, reproduced", "",
            "Regenerate everything on this page (datasets, students, fine-tuning, evaluations, figures) with",
            "", "```", "vicdata study --out eval" + (f" --shipped {cfg.shipped}" if cfg.shipped else ""),
            "```", "",
            f"Config: `{json.dumps(dataclasses.asdict(cfg))}`. Held-out suites: {', '.join(HELDOUT)} "
            f"({cfg.episodes} episodes per controller and suite, one wall each, the same seeds for every "
            f"controller). Every student is the study's MLP on `{cfg.features}` inputs (unless its row says "
            f"otherwise), trained by behaviour cloning of the privileged teacher plus {cfg.dagger} DAgger rounds "
            f"of {cfg.dagger_episodes} episodes on its dataset's surfaces ("
            + ("rolled out as deployed, through the output low-pass" if cfg.dagger_rollout == "deployed"
               else "rolled out with the network's raw output, the output low-pass off: `--dagger-rollout raw`")
            + "); "
            + (f"'{tuned}' is the fine-tuned student `{cfg.shipped}` (`--shipped`). " if cfg.shipped
               else f"'{tuned}' fine-tunes 'BC'. ")
            + f"(a) and (b) show '{learned}', the student that ships by the rule of (c). "
            + f"This run: {minutes:.1f} min on this machine (stages an earlier run finished are reused from "
              f"`work/` and named in the log at the end). Metrics: `eval/README.md`; contact lost = time "
              f"while sliding with the true contact force ≤ {CONTACT_FLOOR_N} N.", "",
            "Every comparison below is **paired**: the mean per-episode difference (same wall, same seed) "
            "± its 95 % interval (Student t); the verdict in bold is generated from the interval and says "
            "**tied** wherever it holds zero.", ""]


def _by_label(table: pd.DataFrame) -> pd.DataFrame:
    """The table with ``policy`` set to the study's labels (the criterion pairs by ``policy``)."""
    return table.assign(policy=table["controller"])


def criterion_section(main: pd.DataFrame, learned: str, cfg) -> list[str]:
    """The verdict in the study's terms (:mod:`vicdata.evaluation.criterion`): each held-out
    family judged by its headline metrics for the shipped student, the recipe's other training
    seeds and the two teachers; return beside it, judging nothing."""
    controllers = list(dict.fromkeys(main["controller"]))
    seeds = [seed_label(s) for s in cfg.bc_seeds if seed_label(s) in controllers]
    who = [c for c in [learned, *seeds, "BC" if learned != "BC" else None, "teacher", REACTIVE]
           if c in controllers]
    if MID not in controllers or learned not in who:
        return []
    verdicts = criterion(_by_label(main), who)
    crit = Criterion()
    students = [learned, *seeds]
    lines = ["## The verdict in the study's terms", "",
             "Each held-out family is judged by its headline metrics, never by return: flat walls by the tilt "
             "on high-friction patches, steps by the pitch-rate RMS, rock by position and attitude RMSE. A "
             "controller passes a family when it keeps the tool on the wall (no unstable episode; mean contact "
             f"loss and the paired upper bound of its excess over mid/mid within {crit.margin_s:.2f} s, "
             f"{100 * crit.contact_margin_share:.0f} % of the slide), beats mid k_l / mid k_a on every headline "
             "metric (paired upper bound below 0) and comes within "
             f"{100 * crit.non_inferiority:.0f} % of the best constant that keeps contact on each (paired upper "
             "bound); overall, no single constant may be as good on every family. The margins were fixed before "
             "any held-out run (`docs/evaluation.md`, the study's criterion). "
             + (f"'{learned}' is the recipe at seed {cfg.seed}. " if learned == "BC" else f"'{learned}' is the shipped student. ")
             + (f"{', '.join(repr(s) for s in seeds)} are the same recipe at its other training seeds. " if seeds else "")
             + "A failing cell gives every clause it misses (paired mean ± 95 % half-width, and the margin).", "",
             criterion_markdown(verdicts), ""]
    passed = [s for s in students if bool(verdicts.loc[verdicts.controller == s, "passes_all"].iloc[0])]
    fails = []
    for s in students:
        rows = verdicts[(verdicts.controller == s) & ~verdicts.passes]
        if len(rows):
            fails.append(f"'{s}' fails {', '.join(rows['family'])}")
    lines.append(f"→ {len(passed)} of {len(students)} training seeds of the recipe pass every held-out family"
                 + (f" ({'; '.join(fails)})." if fails else "."))
    return lines + ["", "Return beside the verdict (it gates nothing), paired against mid/mid:", "",
                    return_markdown(verdicts), ""]


def best_constant_claims(rows: pd.DataFrame, learned: str, metric: str) -> str:
    """'learned − the best constant that keeps contact on ``metric``: d ± h (paired) → verdict
    (margin m)', or why there is none."""
    sub, crit = _by_label(rows), Criterion()
    best = best_feasible(sub, metric, crit)
    if best is None:
        return f"no constant keeps contact (mean contact lost ≤ {crit.margin_s:.2f} s)"
    margin = crit.non_inferiority * sub.loc[sub.policy == best, metric].mean()
    d = paired(rows, learned, best, metric, by="controller")
    word = "non-inferior" if d.n and d.high <= margin else "not shown non-inferior"
    return (f"{learned} − the best constant that keeps contact ({best}): {d.text()} → **{word}** "
            f"(margin +{margin:.3g})")


def tilt_section(main: pd.DataFrame, learned: str, consts: list[str], figs: Path, rel) -> list[str]:
    """(a): tilt on high-friction patches of the shipped student, the teacher and the constants,
    with the contact it was bought with."""
    m = _means(main, KEYS)
    a = m["high_friction_pitch_deg"].unstack(0)[list(HELDOUT)]
    a = a.reindex([c for c in [learned, "teacher"] + consts if c in a.index])
    lost = m["contact_loss_s"].unstack(0)[list(HELDOUT)].reindex(a.index)
    fa = figures.grouped_bars(a.T, figs / "a_high_friction_tilt.png", "(a) tilt on high-friction patches",
                              r"mean |pitch| on $\mu \geq 0.4$ [deg]")
    lines = ["## (a) Tilt on high-friction patches, learned vs constant", "", f"![(a)]({rel(fa)})", "",
             _md(a.T.rename_axis("mean |pitch| [deg]"), {c: "{:.2f}" for c in a.index}), "",
             _md(lost.T.rename_axis("contact lost [s]"), {c: "{:.3f}" for c in lost.index}), ""]
    if MID in consts:
        for fam in HELDOUT:
            rows = _suite(main, fam)
            ratio = a.loc[learned, fam] / a.loc[MID, fam]
            lines.append(f"- {fam}: {learned} tilt {a.loc[learned, fam]:.2f}° = {ratio:.2f}× mid/mid "
                         f"({a.loc[MID, fam]:.2f}°); "
                         + claim(rows, learned, MID, "high_friction_pitch_deg", False, ("lower", "higher")) + "; contact lost "
                         + claim(rows, learned, MID, "contact_loss_s", False, ("less", "more")) + "; "
                         + best_constant_claims(rows, learned, "high_friction_pitch_deg") + ".")
    return lines + ["", "(Zhang et al., RA-L 2022, report 1.3° for their learned policy against 4.9° for their constant baseline.) A low tilt bought by leaving the wall is no "
                    "win: read it beside the contact table.", ""]


def rock_section(main: pd.DataFrame, learned: str, consts: list[str], figs: Path, rel) -> list[str]:
    """(b): the shipped student against the nine constants, on rock-like walls and on every
    held-out suite: return and domination."""
    rock = _means(main, KEYS).loc["heldout-rock"].reindex([learned, "teacher"] + consts)
    rock_rows = _suite(main, "heldout-rock")
    dom = dominated_by(rock_rows, learned, TRACKING, consts, by="controller")
    fb = figures.scatter(main, [learned] + consts, figs / "b_scatter.png")
    lines = ["## (b) The learned policy vs all nine constant gains on rock-like walls", "",
             f"![(b)]({rel(fb)})", "", _md(rock[KEYS].rename_axis("heldout-rock"), FMT), "",
             f"On heldout-rock {learned} has {return_sentence(rock_rows, learned, consts, by='controller')}; "
             f"dominated in (position RMSE, attitude RMSE, contact lost; paired intervals) by: "
             f"{', '.join(dom) if dom else 'none'}. The scatter shows every held-out family.", ""]
    lines += two_axes_lines(rock_rows, learned, consts) + [""]
    for fam in HELDOUT:
        rows = _suite(main, fam)
        d = dominated_by(rows, learned, TRACKING, consts, by="controller")
        lines.append(f"- {fam}: {return_sentence(rows, learned, consts, by='controller')}; dominated by: "
                     f"{', '.join(d) or 'none'}; unstable episodes: "
                     f"{int(rows[rows.controller == learned].unstable.sum())}.")
    return lines + [""]


def two_axes_lines(rows: pd.DataFrame, learned: str, consts: list[str]) -> list[str]:
    """The rock on the paper's two axes (position, attitude RMSE): the constants that track better
    than ``learned`` on each and the contact they lose, and the paired comparison with the best
    constant that keeps contact on each axis."""
    m = rows.groupby("controller")[["position_rmse_m", "attitude_rmse_deg", "contact_loss_s"]].mean()
    me = m.loc[learned]
    sub = _by_label(rows)
    crit = Criterion()

    def named(cs):
        return ", ".join(f"{c} ({m.loc[c, 'position_rmse_m'] * 1000:.1f} mm, {m.loc[c, 'attitude_rmse_deg']:.2f}°, "
                         f"contact lost {m.loc[c, 'contact_loss_s']:.3f} s"
                         + ("" if feasible(sub, c, crit) else ": leaves the wall") + ")" for c in cs) or "none"

    out = [f"On the paper's two axes, {learned} tracks at {me.position_rmse_m * 1000:.1f} mm and "
           f"{me.attitude_rmse_deg:.2f}° (contact lost {me.contact_loss_s:.3f} s); a constant that keeps contact "
           f"loses at most {crit.margin_s:.2f} s:", ""]
    for metric, axis in (("position_rmse_m", "position"), ("attitude_rmse_deg", "attitude")):
        better = [c for c in consts if c in m.index and m.loc[c, metric] < me[metric]]
        out.append(f"- better in {axis}: {named(better)}; " + best_constant_claims(rows, learned, metric) + ".")
    both = [c for c in consts if c in m.index and m.loc[c, "position_rmse_m"] < me.position_rmse_m
            and m.loc[c, "attitude_rmse_deg"] < me.attitude_rmse_deg]
    out.append(f"- better on both axes (lower left of {learned} in the scatter): {named(both)}.")
    return out


def finetune_section(main: pd.DataFrame, curves: dict, budget: dict, cfg, tuned: str, rule_sentence: str,
                     figs: Path, rel) -> list[str]:
    """(c): BC, BC + PPO and direct RL at an equal budget, and the RL teacher: learning curves,
    budgets in simulator steps, held-out returns and contact, the paired claims and the shipping
    rule's sentence (:func:`vicdata.study.shipping.shipping_decision`)."""
    controllers = list(dict.fromkeys(main["controller"]))
    m = _means(main, KEYS)
    offsets = {k: (budget.get("BC + PPO", {}).get("labelled") or 0) if k.startswith("BC + PPO") else 0 for k in curves}
    fc = figures.learning_curves(curves, offsets, figs / "c_learning_curves.png", cfg.curve_episodes)
    order = [c for c in ["BC, no DAgger", "BC", tuned, "direct RL", "RL teacher", "teacher"] if c in controllers]
    c3 = m.loc[:, "reward"].unstack(0).reindex(order)[list(HELDOUT)]
    lost3 = m.loc[:, "contact_loss_s"].unstack(0).reindex(order)[list(HELDOUT)]
    lines = ["## (c) BC vs BC + PPO vs direct RL at an equal budget; the RL teacher", "", f"![(c)]({rel(fc)})", "",
             f"Left: the learning curves against RL environment steps; right: against every simulator step "
             f"spent (teacher-labelled + RL). BC + PPO and direct RL keep their best checkpoint on "
             f"`{cfg.select_surfaces or cfg.ppo_surfaces}` (the same rule for both; contact-constrained), "
             "where their curve is scored; the RL teacher keeps its last policy and is scored on its training "
             "surfaces. Budgets in simulator steps (every step the teacher labelled counts: the BC dataset and "
             "the DAgger rollouts; RL steps are environment steps with the reward):", ""]
    lines += _budget_lines(budget, tuned, controllers)
    judged = [c for c in ["BC", tuned, "direct RL", "RL teacher"] if c in controllers]
    if MID in controllers and judged:
        lines += ["", "By the study's criterion (each held-out family by its headline metrics; return below, "
                  "judging nothing):", "", criterion_markdown(criterion(_by_label(main), judged))]
    lines += ["", "Held-out returns:", "", _md(c3.rename_axis("controller"), {f: "{:.1f}" for f in HELDOUT}), "",
              "Held-out contact lost [s]:", "", _md(lost3.rename_axis("controller"), {f: "{:.3f}" for f in HELDOUT}), ""]
    for fam in HELDOUT:
        rows = _suite(main, fam)
        parts = [claim(rows, tuned, "BC", "reward", True, ("higher", "lower"))]
        if "direct RL" in controllers:
            parts.append(claim(rows, "direct RL", tuned, "reward", True, ("higher", "lower")))
        if "RL teacher" in controllers:
            parts.append(claim(rows, "RL teacher", "teacher", "reward", True, ("higher", "lower")))
            parts.append("contact lost " + claim(rows, "RL teacher", "teacher", "contact_loss_s", False, ("less", "more")))
        lines.append(f"- {fam}: " + "; ".join(parts) + ".")
    return lines + ["", rule_sentence
                    + " This study fine-tunes one training seed (`research/probes/finetune.py` trains three).", ""]


def _budget_lines(budget: dict, tuned: str, controllers: list[str]) -> list[str]:
    """One line per trained controller of (c): its simulator steps."""
    who = [("BC", "BC"), (tuned, "BC + PPO"), ("direct RL", "direct RL")]
    who += [("RL teacher", "RL teacher")] if "RL teacher" in controllers else []
    return [f"- {name}: {_budget_text(budget, key)}" for name, key in who]


def rl_teacher_section(controllers: list[str], validation: pd.DataFrame | None) -> list[str]:
    """The end of (c): what the RL teacher is, and whether it may label the catalogue, judged on
    the validation walls (nothing without an RL teacher)."""
    if "RL teacher" not in controllers:
        return []
    lines = ["The RL teacher is PPO on privileged inputs (true friction at and ahead of the tip, the surface "
             "ahead, the applied gains) plus the student's features: a teacher, not deployable. Which teacher "
             "labels the catalogue is decided on the validation walls (a higher return on every "
             "family, paired), not on these held-out suites:", ""]
    if validation is None or "RL teacher" not in set(validation["controller"]):
        return lines
    wins = []
    for fam in sorted(set(validation["surface_family"]), key=lambda f: ("flat" not in f, "step" not in f, f)):
        rows = _suite(validation, fam)
        d = paired(rows, "RL teacher", "teacher", "reward", by="controller")
        wins.append(d.n > 0 and d.low > 0)
        lines.append(f"- {fam} ({d.n} walls): " + claim(rows, "RL teacher", "teacher", "reward", True,
                                                       ("higher", "lower"))
                     + "; contact lost " + claim(rows, "RL teacher", "teacher", "contact_loss_s", False,
                                                 ("less", "more")) + ".")
    return lines + ["", "→ " + ("the RL teacher is higher on every validation family: it may label the catalogue."
                                if all(wins) else "not higher on every validation family: the catalogue stays "
                                "labelled by the handcrafted teacher."), ""]


def lowpass_section(main: pd.DataFrame, cfg, figs: Path, rel) -> list[str]:
    """(d): the low-pass ablation, BC against its twin on the other feature set."""
    m = _means(main, KEYS)
    twin = twin_label(cfg)
    d4 = m.reindex(["BC", twin], level=1)[["reward", "attitude_rmse_deg", "high_friction_pitch_deg",
                                           "contact_loss_s", "gain_smoothness", "unstable"]]
    fd = figures.grouped_bars(m["reward"].unstack(0).reindex(["BC", twin])[list(HELDOUT)], figs / "d_lowpass.png",
                              "(d) low-pass ablation: return", "return")
    lines = ["## (d) Low-pass ablation", "",
             f"Both students clone the same teacher data the same way; 'BC' reads `{cfg.features}`, "
             f"'{twin}' reads `{lowpass_twin(cfg.features)}`. Gain smoothness is the mean |change of the "
             "applied gains| per second.", "", f"![(d)]({rel(fd)})", "",
             _md(d4.reset_index(level=1).rename_axis("suite"), FMT), ""]
    return lines + [f"- {fam}: " + claim(_suite(main, fam), twin, "BC", "reward", True, ("higher", "lower")) + "."
                    for fam in HELDOUT] + [""]


def flight_section(flight: pd.DataFrame, cfg, figs: Path, rel) -> list[str]:
    """(e): the noise-free and the noisy-trained student on the flight-like model."""
    fl = _means(flight, KEYS)
    e5 = fl[["reward", "attitude_rmse_deg", "high_friction_pitch_deg", "contact_loss_s", "unstable"]]
    fe = figures.grouped_bars(fl["reward"].unstack(0).reindex(list(dict.fromkeys(flight["controller"])))[list(HELDOUT)],
                              figs / "e_flight_like.png", "(e) evaluated on the flight-like model: return", "return")
    lines = ["## (e) Noise-free vs noisy training, evaluated on the flight-like model", "",
             f"Evaluation sim: `{json.dumps(FLIGHT_LIKE)}` — the lag + rate-limited actuator, rotor vibration "
             "and F/T bias drift of `vicdata synth-flights`. The noise-free student trained on the default sim "
             f"(`{cfg.all_dataset}`), the noisy one on `{cfg.noisy_dataset}`.", "",
             f"![(e)]({rel(fe)})", "", _md(e5.reset_index(level=1).rename_axis("suite"), FMT), ""]
    return lines + [f"- {fam}: " + claim(_suite(flight, fam), "BC, noisy training", "BC", "reward", True,
                                         ("higher", "lower")) + "." for fam in HELDOUT] + [""]


def families_section(main: pd.DataFrame, figs: Path, rel) -> list[str]:
    """(f): one student on every surface family against one student per family (the families
    the study trained one for)."""
    m = _means(main, KEYS)
    trained = set(main["controller"])
    families = [f for f in FAMILIES if f"BC, {f} only" in trained]
    if not families:
        return []
    fam_rows = []
    for f in families:
        suite = f"heldout-{f}"
        for who in ("BC", f"BC, {f} only"):
            r = m.loc[(suite, who)]
            fam_rows.append({"suite": suite, "student": who, **{k: r[k] for k in ("reward", "attitude_rmse_deg",
                                                                                  "contact_loss_s", "unstable")}})
    ff = figures.grouped_bars(m["reward"].unstack(0).reindex(["BC"] + [f"BC, {f} only" for f in families])[list(HELDOUT)],
                              figs / "f_families.png", "(f) one student for all families vs one per family: return",
                              "return")
    lines = ["## (f) One student on all surface families vs one per family", "", f"![(f)]({rel(ff)})", "",
             _md(pd.DataFrame(fam_rows).set_index("suite"), FMT), ""]
    return lines + [f"- heldout-{f}: " + claim(_suite(main, f"heldout-{f}"), f"BC, {f} only", "BC", "reward", True,
                                               ("higher", "lower")) + "." for f in families] + [""]


def log_section(log: list[str]) -> list[str]:
    """The run's log: what each stage did or reused."""
    return ["## Log", ""] + [f"- {t}" for t in log] + [""]


def preview_section(main: pd.DataFrame, learned: str) -> list[str]:
    """The price of no preview on every held-out suite: the teacher, the teacher without its
    look-ahead rules (``teacher:reactive``) and the student, paired (nothing when the evaluation
    has no reactive teacher)."""
    if REACTIVE not in set(main["controller"]):
        return []
    gap = preview_gap(main, [learned], by="controller")
    return ["## The price of no preview", "",
            "The handcrafted teacher reads the ground ahead of the tool (its step, rough-ground and recede "
            f"rules); `{REACTIVE}` is the same rule with all of them switched off, and no deployable student "
            "reads what they read. The gap is reported, not used as a bar (the student's contact is held to "
            "constant mid/mid and to the reactive teacher by the selection rule, docs/evaluation.md).", "",
            gap_markdown(gap), ""]


def lerobot_section(table: pd.DataFrame, info: dict, cfg, figs: Path, rel) -> list[str]:
    """(g): LeRobot's policies beside the MLP, the teacher and the grid, paired on the same
    episodes; training wall time and per-step inference time of each."""
    controllers = list(dict.fromkeys(table["controller"]))
    lr = [c for c in info if c in controllers and "args" in info[c]]
    mlps = [c for c in ("BC", "BC, no DAgger") if c in controllers]
    consts = [c for c in controllers if c.startswith("const")]
    m = _means(table, KEYS)
    who = lr + mlps + ["teacher"]
    fg = figures.grouped_bars(m["reward"].unstack(0).reindex(who)[list(HELDOUT)], figs / "g_lerobot.png",
                              "(g) LeRobot policies vs the MLP student: return", "return")
    samples = cfg.lerobot_steps * cfg.lerobot_batch_size
    lines = ["## (g) LeRobot's ACT and diffusion on the same teacher data", "",
             f"Trained with `lerobot-train` on the teacher data the MLP students learned from: `{cfg.all_dataset}` "
             f"featurized with `{cfg.lerobot_features}` (`observation.state`"
             + (" = the MLP's inputs; " if cfg.lerobot_features == cfg.features else
                f": the inputs of the MLP student they were first compared with; the MLP now reads "
                f"`{cfg.features}`; ") +
             "`observation.environment_state` = the contact-frame wrench and the IMU), only the train and "
             "validation episodes the MLP fitted and early-stopped on, and only the columns the policies read "
             f"(`vicdata featurize --slim --split train+validation`). {cfg.lerobot_steps:,} updates at batch "
             f"{cfg.lerobot_batch_size} ({samples:,} samples) each, on one CPU thread, 2 trainings in parallel; "
             "no simulator steps beyond the dataset's (the MLP 'BC' also spent its DAgger rollouts: (c)). "
             "CPU-sized configurations (everything else LeRobot 0.4's defaults):", ""]
    for c in lr:
        lines.append(f"- {c}: `{' '.join(info[c]['args'])}`")
    lines += ["", "They run in vicdata's closed loop (`--policies lerobot:CHECKPOINT_DIR`) with LeRobot's own pre- and "
              "post-processors and action chunking, through the same safety layer, on the same walls and seeds as "
              "every row of this page (an evaluation of their own, paired by wall and seed).", "",
              f"![(g)]({rel(fg)})", "",
              _md(m["reward"].unstack(0).reindex(who)[list(HELDOUT)].rename_axis("return"),
                  {f: "{:.1f}" for f in HELDOUT}), "",
              _md(m["contact_loss_s"].unstack(0).reindex(who)[list(HELDOUT)].rename_axis("contact lost [s]"),
                  {f: "{:.3f}" for f in HELDOUT}), "",
              _md(m["high_friction_pitch_deg"].unstack(0).reindex(who)[list(HELDOUT)]
                  .rename_axis("high-friction |pitch| [deg]"), {f: "{:.2f}" for f in HELDOUT}), "",
              "Gain smoothness (mean |change of the applied gains| per second; the reward's action term "
              "charges it):", "",
              _md(m["gain_smoothness"].unstack(0).reindex(who)[list(HELDOUT)].rename_axis("gain smoothness"),
                  {f: "{:.3f}" for f in HELDOUT}), ""]
    lines += _times_table(info, lr + mlps) + _terms_table(info.get("_terms"))
    for fam in HELDOUT:
        rows = _suite(table, fam)
        for c in lr:
            parts = [claim(rows, c, b, "reward", True, ("higher", "lower")) for b in mlps + ["teacher"]]
            parts.append("contact lost " + claim(rows, c, "BC", "contact_loss_s", False, ("less", "more")))
            lines.append(f"- {fam}: " + "; ".join(parts) + f"; {c} has "
                         + return_sentence(rows, c, consts, by="controller") + ".")
    lines.append("")
    return lines


def _times_table(info: dict, who: list[str]) -> list[str]:
    """(g)'s table of training wall time and per-step inference time, one row per controller."""
    lines = ["Training wall time and inference time of one control step (batch 1, one torch thread, a whole "
             "closed-loop episode; chunking policies predict on some steps and pop their queue on the others, so "
             "the max is one prediction; the control period is 10 ms):", "",
             "| controller | training wall time [s] | s per update (median) | mean [ms] | p99 [ms] | max [ms] |",
             "|---|---|---|---|---|---|"]
    for c in who:
        st, train, pace = info[c]["step"], info[c].get("train_s"), info[c].get("update_s")
        train = "not recorded (an earlier run)" if train is None else f"{train:.0f}" + (
            " (BC + DAgger rollouts)" if c == "BC" else "")
        lines.append(f"| {c} | {train} | {'—' if pace is None else f'{pace:.2f}'} | {st['mean_ms']:.2f} | "
                     f"{st['p99_ms']:.2f} | {st['max_ms']:.2f} |")
    return lines + ["", "(The training wall time includes any while the 2 cores were shared with other jobs; the "
                    "median time per update, from LeRobot's own log, is the pace of an unshared run.)", ""]


def _terms_table(terms: dict | None) -> list[str]:
    """(g)'s reward terms summed over an episode, one row per (controller, suite); nothing
    without them."""
    if not terms:
        return []
    by = terms["by"]
    names = list(next(iter(next(iter(by.values())).values())))
    lines = [f"Where the return goes: the reward's terms summed over an episode, mean of the first "
             f"{terms['episodes']} episodes of each suite (the same walls and seeds as above); r_action "
             "charges every turn of the commanded gain vector, so a policy that jumps at each new action "
             "chunk pays there even when the safety layer smooths what is applied:", "",
             "| controller | suite | " + " | ".join(names) + " |", "|---" * (len(names) + 2) + "|"]
    for who, suites in by.items():
        for fam, vals in suites.items():
            lines.append(f"| {who} | {fam} | " + " | ".join(f"{vals[n]:.1f}" for n in names) + " |")
    return lines + [""]
