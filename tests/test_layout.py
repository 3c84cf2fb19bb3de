"""The package's import layout: which parts may import which (every import statement counts,
function-local ones too)."""
import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def import_graph() -> dict[str, set[str]]:
    """vicdata module -> the vicdata modules its import statements name."""
    modules = {}
    for path in (ROOT / "vicdata").rglob("*.py"):
        parts = path.relative_to(ROOT).with_suffix("").parts
        modules[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    graph = {}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        named = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                named |= {a.name for a in node.names}
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = package.split(".")[:len(package.split(".")) - node.level + 1]
                    base = ".".join(up + ([base] if base else []))
                named |= {base} | {f"{base}.{a.name}" for a in node.names}
        graph[name] = {m for m in named if m in modules and m != name}
    return graph


def reaches(graph, start: str, goal: str) -> bool:
    seen, todo = set(), [start]
    while todo:
        m = todo.pop()
        if m == goal:
            return True
        if m not in seen:
            seen.add(m)
            todo += graph.get(m, ())
    return False


def test_policies_and_learn_do_not_import_each_other():
    """``vicdata.learn`` uses the policy interface and the handcrafted teacher; the policy
    interface never pulls in students (the string -> policy factory sits above both). Breaks when
    a module of ``vicdata/policies`` imports one of ``vicdata/learn``."""
    graph = import_graph()

    def inside(m, pkg):
        return m == pkg or m.startswith(pkg + ".")
    back = sorted((a, b) for a, bs in graph.items() for b in bs
                  if inside(a, "vicdata.policies") and inside(b, "vicdata.learn"))
    assert back == []
    assert any(inside(a, "vicdata.learn") and inside(b, "vicdata.policies") for a, bs in graph.items() for b in bs)


def test_bc_and_dagger_share_the_fitting_code_without_a_cycle():
    """bc runs DAgger, DAgger refits with :mod:`vicdata.learn.fit`; breaks if dagger (or anything
    it imports) imports bc again."""
    graph = import_graph()
    assert "vicdata.learn.dagger" in graph["vicdata.learn.bc"]
    assert not reaches(graph, "vicdata.learn.dagger", "vicdata.learn.bc")
    assert "vicdata.learn.fit" in graph["vicdata.learn.dagger"] and "vicdata.learn.fit" in graph["vicdata.learn.bc"]


def test_finetune_and_the_rl_teacher_share_the_ppo_toolkit_only():
    """Fine-tuning and the RL teacher both build on the PPO toolkit (vicdata.learn.ppo), which
    reaches neither; they do not import each other."""
    graph = import_graph()
    for command in ("vicdata.learn.finetune", "vicdata.learn.rl_teacher"):
        assert "vicdata.learn.ppo" in graph[command]
        assert not reaches(graph, "vicdata.learn.ppo", command)
    assert not reaches(graph, "vicdata.learn.finetune", "vicdata.learn.rl_teacher")
    assert not reaches(graph, "vicdata.learn.rl_teacher", "vicdata.learn.finetune")


def test_the_dataset_reader_and_provenance_do_not_import_each_other():
    """Reading a dataset recovers the provenance another tool dropped; provenance needs only the
    v3.0 layout and vicdata's home. Breaks if provenance (or anything it imports) imports the
    reader again."""
    graph = import_graph()
    assert "vicdata.data.provenance" in graph["vicdata.data.load"]
    assert not reaches(graph, "vicdata.data.provenance", "vicdata.data.load")
