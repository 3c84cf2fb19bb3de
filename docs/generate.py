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


def results_table() -> str:
    """The shipped student against the teacher and the best constant on each held-out suite,
    from the committed report: means, and paired differences with their 95 % intervals."""
    import pandas as pd

    from vicdata.evaluation.paired import paired, verdict

    table = pd.read_csv(REPORT / "metrics.csv")
    student = STUDENT
    rows = {"return": [], "vs": [], "contact": [], "tracking": []}
    words: dict[str, list[str]] = {}
    for suite in SUITES:
        t = table[table["surface_family"] == suite]
        means = t.groupby("policy")["reward"].mean()
        consts = means[[p.startswith("const ") for p in means.index]]
        best = consts.idxmax()
        d = paired(t, student, best, "reward")
        word = verdict(d, True, "higher", "lower")
        lost = t.groupby("policy")["contact_loss_s"].mean()
        pos = t.groupby("policy")["position_rmse_m"].mean() * 1000
        att = t.groupby("policy")["attitude_rmse_deg"].mean()
        rows["return"].append(f"{means['teacher']:.1f} / **{means[student]:.1f}** / {consts[best]:.1f} "
                              f"({best.removeprefix('const ')})")
        rows["vs"].append(f"{d.mean:+.1f} ± {d.half:.1f} **{word}**")
        words.setdefault(word, []).append(suite)
        rows["contact"].append(f"{lost['teacher']:.3f} / {lost[student]:.3f} / {lost['const mid k_l / mid k_a']:.3f}")
        rows["tracking"].append(f"{pos[student]:.1f} mm, {att[student]:.2f}°")
    n = int(table[(table["policy"] == student) & (table["surface_family"] == SUITES[0])].shape[0])
    head = ["| 16 walls per suite, paired episodes | " + " | ".join(f"`{s}`" for s in SUITES) + " |",
            "|---|" + "---|" * len(SUITES)]
    body = [f"| return: teacher / **{student}** / best constant | " + " | ".join(rows["return"]) + " |",
            f"| {student} − best constant (95 % interval) | " + " | ".join(rows["vs"]) + " |",
            f"| contact lost per slide [s]: teacher / {student} / mid-mid | " + " | ".join(rows["contact"]) + " |",
            f"| {student}: position, attitude RMSE | " + " | ".join(rows["tracking"]) + " |"]
    note = (f"From [`eval/report-bc-force-all/`](eval/report-bc-force-all/summary.md) ({n} episodes per "
            f"controller and suite, seed 0), measured at commit `{_commit(REPORT / 'metrics.csv')}`. "
            "The teacher is privileged (it reads the friction and the ground ahead); the constants are the "
            "3 × 3 grid of low/mid/high k_l × k_a.")
    said = {"higher": "higher than the best constant on", "lower": "lower than the best constant on",
            "tied": "tied with the best constant on"}
    claim = f"In return, {student} is " + "; ".join(
        f"{said[w]} {', '.join(f'`{x}`' for x in suites)}" for w, suites in words.items()) + \
        " (paired over the same walls and seeds; \"tied\" where the 95 % interval holds zero)."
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
