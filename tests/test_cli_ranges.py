"""Every numeric option of every command declares its range, and a value outside it (below, above,
NaN, infinite) is refused in one line (exit 2) before anything is written."""
from __future__ import annotations

import math
import re
import typing

import pytest
from typer.testing import CliRunner

from vicdata.cli import COMMANDS, app, command
from vicdata.config import parse_range

runner = CliRunner()
RANGE = re.compile(r"\(range: (.+)\)$")

REQUIRED = {
    "rollout": ["--policy", "teacher"], "generate": ["--surfaces", "train-flat", "--episodes", "1"],
    "train-bc": ["--dataset", "d"], "finetune": ["--policy", "bc-force-all"],
    "eval": ["--policies", "teacher", "--surfaces", "train-flat"], "export-mcap": ["some-dataset"],
    "replay": ["bc-force-all", "--dataset", "d"], "synth-flights": [], "train-teacher": [], "study": [],
}
"""Valid values of each command's other required options (the range check comes first)."""


def _number_type(param):
    """int or float for a numeric option (None otherwise)."""
    tp = param.type_descriptor.annotation
    args = [a for a in typing.get_args(tp) if a is not type(None)]
    tp = args[0] if len(args) == 1 else tp
    return tp if tp in (int, float) else None


def _numeric(param) -> bool:
    return _number_type(param) is not None or bool(RANGE.search(param.help or ""))


def _params():
    for name in COMMANDS:
        for param in command(name).params:
            if param.name != "help" and _numeric(param):
                yield name, param


def test_every_numeric_option_declares_its_range():
    missing = [f"{name} {p.opts[0]}" for name, p in _params() if not RANGE.search(p.help or "")]
    assert not missing, missing


def _outside(rule: str, integer: bool) -> list[str]:
    lo, lo_closed, hi, hi_closed = parse_range(rule)
    out = ["nan", "inf"] if not integer else ["1e400"]        # an integer option rejects a float form anyway
    if not math.isinf(lo):
        out.append(str(int(lo) - 1 if integer else (lo - 1.0 if lo_closed else lo)))
    if not math.isinf(hi):
        out.append(str(int(hi) + 1 if integer else (hi * 2 + 1 if hi_closed else hi)))
    return out


CASES = [(name, p.opts[0], value) for name, p in _params() if RANGE.search(p.help or "")
         for value in _outside(RANGE.search(p.help).group(1), _number_type(p) is int)]


@pytest.mark.parametrize("name, option, value", CASES, ids=[f"{n} {o} {v}" for n, o, v in CASES])
def test_a_value_outside_the_range_is_one_line_and_writes_nothing(tmp_path, name, option, value):
    out = tmp_path / "out"
    takes_out = any(p.name == "out" for p in command(name).params)
    args = [name, *REQUIRED.get(name, []), f"{option}={value}"] + (["--out", str(out)] if takes_out else [])
    result = runner.invoke(app, args)
    assert result.exit_code == 2, (args, result.output)
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), (args, result.output)
    assert option in lines[0] and "Missing" not in lines[0], lines[0]       # refused for this value
    assert not out.exists()
