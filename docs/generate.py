"""Regenerate the pages that are made from the code and the committed reports, so they cannot drift:

* ``docs/cli.md`` from the ``vicdata`` command-line app itself;
* the results table in ``README.md`` (between the ``results`` markers) from the shipped
  student's committed held-out report, ``eval/report-bc-force-all/metrics.csv``.

    python docs/generate.py            # rewrite both
    python docs/generate.py --check    # exit 1 if either is stale (the tests do the same)
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CLI_PAGE = ROOT / "docs" / "cli.md"
README = ROOT / "README.md"
REPORT = ROOT / "eval" / "report-bc-force-all"
STUDENT = "bc-force-all"
SUITES = ("heldout-flat", "heldout-step", "heldout-rock")
BEGIN, END = "<!-- results:begin (python docs/generate.py) -->", "<!-- results:end -->"


# -- the code blocks of a page --------------------------------------------------------------
def code_blocks(markdown: str, language: str) -> list[str]:
    """The fenced code blocks of ``language`` in a Markdown text, in order."""
    blocks, current = [], None
    for line in markdown.splitlines():
        if current is None and line.strip() == f"```{language}":
            current = []
        elif current is not None and line.strip() == "```":
            blocks.append("\n".join(current) + "\n")
            current = None
        elif current is not None:
            current.append(line)
    return blocks


def quick_start() -> str:
    """The README's quick start: its first shell block after the "Quick start" heading."""
    return code_blocks(README.read_text().split("## Quick start", 1)[1], "bash")[0]


# -- the command line ------------------------------------------------------------------------
def _option_row(param) -> str:
    if param.param_type_name == "argument":
        names = f"`{param.name.upper()}` (argument)"
    else:
        names = ", ".join(f"`{o}`" for o in list(param.opts) + list(param.secondary_opts))
    if param.required:
        default = "required"
    elif param.default is None or param.default == "" or (isinstance(param.default, (list, tuple)) and not param.default):
        default = ""
    elif getattr(param, "is_flag", False) and param.secondary_opts:
        default = f"`{param.opts[0] if param.default else param.secondary_opts[0]}`"
    else:
        default = f"`{param.default}`"
    text = (getattr(param, "help", None) or "").replace("|", "\\|").replace("\n", " ")
    return f"| {names} | {default} | {text} |"


def cli_markdown() -> str:
    """The reference of every ``vicdata`` command: usage, summary and a table of its options."""
    import typer

    from vicdata.cli import app

    root = typer.main.get_command(app)
    out = ["# Command line", "",
           "Every `vicdata` command, generated from the command-line app by `python docs/generate.py` "
           "(a test fails when this page is stale). `vicdata COMMAND --help` prints the same.", "",
           "| command | what it does |", "|---|---|"]
    ctx = typer.Context(root, info_name="vicdata")
    commands = [(name, root.get_command(ctx, name)) for name in root.list_commands(ctx)]
    for name, cmd in commands:
        out.append(f"| [`{name}`](#vicdata-{name}) | {(cmd.help or '').strip().splitlines()[0]} |")
    out.append("")
    for name, cmd in commands:
        ctx = typer.Context(cmd, info_name=f"vicdata {name}")
        usage = " ".join(cmd.collect_usage_pieces(ctx))
        out += [f"## vicdata {name}", "", (cmd.help or "").strip(), "", "```text", f"vicdata {name} {usage}", "```", ""]
        params = [p for p in cmd.params if p.name != "help"]
        if params:
            out += ["| option | default | meaning |", "|---|---|---|"]
            out += [_option_row(p) for p in params]
            out.append("")
    out += ["## vicdata --version", "", "Prints the installed version.", ""]
    return "\n".join(out)


# -- the results table -----------------------------------------------------------------------
def _commit(path: Path) -> str:
    try:
        return subprocess.run(["git", "log", "-1", "--format=%h", "--", str(path)], cwd=ROOT,
                              capture_output=True, text=True, check=True).stdout.strip() or "uncommitted"
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


UNITS = {"high_friction_pitch_deg": ("tilt on high friction", "°", 1.0),
         "pitch_rate_rms_dps": ("pitch-rate RMS", "°/s", 1.0),
         "position_rmse_m": ("position RMSE", "mm", 1000.0),
         "attitude_rmse_deg": ("attitude RMSE", "°", 1.0)}
"""How each headline metric is named and shown in the table (label, unit, scale)."""


def results_table() -> str:
    """The shipped student and the teacher on each held-out suite by the study's criterion, from
    the committed report: each family's headline metrics against the nominal constant and the best
    feasible one, the verdict, contact lost, and return (reported, judging nothing)."""
    import pandas as pd

    from vicdata.evaluation.criterion import HEADLINE, MID_MID, criterion, family_kind

    table = pd.read_csv(REPORT / "metrics.csv")
    student, teacher = STUDENT, "teacher"
    verdicts = criterion(table, [teacher, student]).set_index(["controller", "family"])

    def value(metric, x):
        _, unit, scale = UNITS[metric]
        sep = "" if unit == "°" else " "
        return f"{x * scale:.2f}{sep}{unit}" if scale == 1.0 else f"{x * scale:.1f}{sep}{unit}"

    head = ["| 16 walls per suite, paired episodes | " + " | ".join(f"`{s}`" for s in SUITES) + " |",
            "|---|" + "---|" * len(SUITES),
            "| headline metric (lower is better) | " + " | ".join(
                ", ".join(UNITS[m][0] for m in HEADLINE[family_kind(s)]) for s in SUITES) + " |"]
    body = []
    for who in (teacher, student):
        cells = []
        for s in SUITES:
            r = verdicts.loc[(who, s)]
            shown = ", ".join(value(m, r[m]) for m in HEADLINE[family_kind(s)])
            cells.append(f"{'**pass**' if r['passes'] else 'fail'}: {shown}")
        body.append(f"| {'**' + who + '**' if who == student else who} | " + " | ".join(cells) + " |")
    best_cells, gap_cells, nominal_cells = [], [], []
    for s in SUITES:
        r = verdicts.loc[(student, s)]
        t = table[table["surface_family"] == s]
        best, gap, nominal = [], [], []
        for m in HEADLINE[family_kind(s)]:
            c = r[f"{m}_best_constant"]
            mean = t[t["policy"] == c][m].mean()
            best.append(f"{c.removeprefix('const ')} {value(m, mean)}")
            _, unit, scale = UNITS[m]
            gap.append(f"{r[f'{m}_vs_best'] * scale:+.2f} (bound {r[f'{m}_vs_best_high'] * scale:+.2f}, "
                       f"margin {r[f'{m}_margin'] * scale:.2f}){'' if unit == '°' else ' '}{unit}")
            nominal.append(value(m, t[t["policy"] == MID_MID][m].mean()))
        best_cells.append("; ".join(best))
        gap_cells.append("; ".join(gap))
        nominal_cells.append(", ".join(nominal))
    lost = table.groupby(["surface_family", "policy"])["contact_loss_s"].mean()
    ret = table.groupby(["surface_family", "policy"])["reward"].mean()
    body += [f"| nominal constant (mid k_l / mid k_a) | " + " | ".join(nominal_cells) + " |",
             "| best constant that keeps contact | " + " | ".join(best_cells) + " |",
             f"| {student} − that constant, paired (upper 95 % bound, margin 10 %) | " + " | ".join(gap_cells) + " |",
             f"| contact lost per slide [s]: teacher / {student} / mid-mid | " + " | ".join(
                 f"{lost[(s, teacher)]:.3f} / {lost[(s, student)]:.3f} / {lost[(s, MID_MID)]:.3f}" for s in SUITES) + " |",
             f"| return (reported, judges nothing): teacher / {student} / mid-mid | " + " | ".join(
                 f"{ret[(s, teacher)]:.1f} / {ret[(s, student)]:.1f} / {ret[(s, MID_MID)]:.1f}" for s in SUITES) + " |"]
    n = int(table[(table["policy"] == student) & (table["surface_family"] == SUITES[0])].shape[0])
    passed = [s for s in SUITES if verdicts.loc[(student, s), "passes"]]
    failed = [s for s in SUITES if s not in passed]
    teacher_all = all(verdicts.loc[(teacher, s), "passes"] for s in SUITES)
    claim = (f"By the study's criterion, {student} passes " + (", ".join(f"`{s}`" for s in passed) or "no family")
             + (f" and fails {', '.join(f'`{s}`' for s in failed)}" if failed else "")
             + f"; the teacher passes {'every family' if teacher_all else 'not every family'}. A controller passes "
             "a family when it keeps contact (within 2 % of the slide, also against mid-mid), beats mid-mid on each "
             "headline metric and comes within 10 % of the best constant that keeps contact "
             "([the criterion](docs/evaluation.md#the-studys-criterion)).")
    note = (f"From [`eval/report-bc-force-all/`](eval/report-bc-force-all/summary.md) ({n} episodes per "
            f"controller and suite, seed 0), measured at commit `{_commit(REPORT / 'metrics.csv')}`. "
            "The teacher is privileged (it reads the friction and the ground ahead); the constants are the "
            "3 × 3 grid of low/mid/high k_l × k_a.")
    return "\n".join(head + body + ["", claim, "", note])


def readme_with_table(text: str) -> str:
    if BEGIN not in text or END not in text:
        raise SystemExit(f"{README}: the markers {BEGIN!r} and {END!r} are missing")
    a, rest = text.split(BEGIN, 1)
    _, b = rest.split(END, 1)
    return f"{a}{BEGIN}\n{results_table()}\n{END}{b}"


def main(argv: list[str]) -> int:
    check = "--check" in argv
    stale = []
    for path, new in ((CLI_PAGE, cli_markdown() + "\n"), (README, readme_with_table(README.read_text()))):
        old = path.read_text() if path.exists() else ""
        if old != new:
            stale.append(path)
            if not check:
                path.write_text(new)
    for p in stale:
        print(f"{'stale' if check else 'wrote'}: {p.relative_to(ROOT)}")
    return 1 if check and stale else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
