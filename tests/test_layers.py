"""The declared layers (vicdata.layers) hold for every import of the package."""
from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

import vicdata
from vicdata.extras import EXTRAS
from vicdata.layers import LAYERS, layer_name, layer_of

PACKAGE = Path(vicdata.__file__).parent
BY_NAME = re.compile(r"^vicdata(\.[a-z_][a-z0-9_]*)+(:[A-Za-z_]\w*)?$")
"""A string that names a module to be imported by name (``pkg.mod`` or ``pkg.mod:attr``)."""
MAX_IN_FUNCTION = 15


def module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _is_module(root: Path, dotted: str) -> bool:
    sub = root.joinpath(*dotted.split(".")[1:])
    return sub.with_suffix(".py").is_file() or (sub / "__init__.py").is_file()


def _target(root: Path, base: str, name: str) -> str:
    """``from base import name``: the module ``base.name`` if there is one, else ``base``."""
    return f"{base}.{name}" if _is_module(root, f"{base}.{name}") else base


def imports(path: Path, root: Path) -> list[tuple[str, int, bool, str]]:
    """Every import of the file: (imported module, line, inside a function, how)."""
    me = module_name(path, root)
    package = me if path.name == "__init__.py" else me.rpartition(".")[0]
    out = []

    def visit(node, in_function: bool):
        for child in ast.iter_child_nodes(node):
            inner = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
            if isinstance(child, ast.Import):
                out.extend((a.name, child.lineno, inner, "import") for a in child.names)
            elif isinstance(child, ast.ImportFrom):
                base = child.module or ""
                if child.level:
                    up = package.split(".")[: len(package.split(".")) - (child.level - 1)]
                    base = ".".join(up + ([base] if base else []))
                for a in child.names:
                    target = _target(root, base, a.name) if base.startswith("vicdata") else base
                    out.append((target, child.lineno, inner, "import"))
            elif (isinstance(child, ast.Constant) and isinstance(child.value, str) and BY_NAME.match(child.value)
                  and me != "vicdata.layers" and _is_module(root, child.value.split(":")[0])):
                out.append((child.value.split(":")[0], child.lineno, inner, "by name"))
            visit(child, inner)

    visit(ast.parse(path.read_text(), str(path)), False)
    return out


def violations(root: Path) -> tuple[list[str], list[str]]:
    """(upward imports, in-function imports of non-optional modules), one line each."""
    upward, inside = [], []
    for path in sorted(root.rglob("*.py")):
        me = module_name(path, root)
        for target, line, in_function, how in imports(path, root):
            where = f"{path.relative_to(root.parent)}:{line}"
            if target.split(".")[0] == "vicdata":
                if layer_of(target) > layer_of(me):
                    upward.append(f"{where}: {me} ({layer_name(me)}) imports {target} ({layer_name(target)}) {how}")
                if in_function and how == "import":
                    inside.append(f"{where}: {me} imports {target} inside a function")
            elif in_function and target.split(".")[0] not in EXTRAS:
                inside.append(f"{where}: {me} imports {target} inside a function (not an optional dependency)")
    return upward, inside


def test_every_module_is_in_a_layer():
    for path in PACKAGE.rglob("*.py"):
        layer_of(module_name(path, PACKAGE))          # KeyError names the module


def test_no_import_climbs_a_layer():
    upward, _ = violations(PACKAGE)
    assert not upward, "\n".join(upward)


def test_imports_inside_functions_are_optional_dependencies_only():
    _, inside = violations(PACKAGE)
    assert not inside, "\n".join(inside)
    count = sum(in_function for p in PACKAGE.rglob("*.py") for _, _, in_function, how in imports(p, PACKAGE)
                if how == "import")
    assert count <= MAX_IN_FUNCTION, f"{count} imports inside functions (at most {MAX_IN_FUNCTION})"


def test_a_planted_upward_import_is_named(tmp_path):
    root = tmp_path / "vicdata"
    (root / "sim").mkdir(parents=True)
    (root / "study").mkdir()
    for d in (root, root / "sim", root / "study"):
        (d / "__init__.py").write_text("")
    (root / "study" / "run.py").write_text("X = 1\n")
    (root / "sim" / "model.py").write_text("import numpy\n\ndef f():\n    from vicdata.study.run import X\n"
                                           "    import pandas\n    return X\n")
    upward, inside = violations(root)
    assert upward == ["vicdata/sim/model.py:4: vicdata.sim.model (sim) imports vicdata.study.run (study) import"]
    assert any("vicdata.study.run inside a function" in line for line in inside)
    assert any("pandas inside a function (not an optional dependency)" in line for line in inside)


def test_a_module_named_in_a_string_counts_as_an_import(tmp_path):
    root = tmp_path / "vicdata"
    for package in ("features", "learn"):
        (root / package).mkdir(parents=True)
        (root / package / "__init__.py").write_text("")
    (root / "__init__.py").write_text("")
    (root / "learn" / "fit.py").write_text("def fit(): pass\n")
    (root / "features" / "__init__.py").write_text('LAZY = {"x": "vicdata.learn.fit:fit", "y": "vicdata.json"}\n')
    upward, _ = violations(root)           # a file name that is no module (meta/vicdata.json) is no import
    assert upward == ["vicdata/features/__init__.py:1: vicdata.features (features) imports "
                      "vicdata.learn.fit (learn) by name"]


@pytest.mark.parametrize("module, layer", [("vicdata.policies.base", "base"), ("vicdata.policies.teacher", "policies"),
                                           ("vicdata", "interface"), ("vicdata.sim.batched", "sim")])
def test_longest_prefix_decides(module, layer):
    assert layer_name(module) == layer
    assert [n for n, _ in LAYERS].index(layer) == layer_of(module)
