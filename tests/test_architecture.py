"""The design rules of the package: one direction of dependencies, no cycles, imports at
module top, and one registry the paper layer is described by."""
import ast
import inspect
import subprocess
import sys
from pathlib import Path

import pytest

import airfoil_delay
from airfoil_delay.paper import RESULTS, items, parameters, registry, reproduce, run
from airfoil_delay.paper.results import same_setting

PACKAGE = Path(airfoil_delay.__file__).parent


def _module(path):
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path):
    """``(module imported, inside a function)`` for every import of ``path`` within the package."""
    name = _module(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    nested = {id(n) for f in ast.walk(tree) if isinstance(f, (ast.FunctionDef, ast.AsyncFunctionDef))
              for n in ast.walk(f) if n is not f}
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level:
            base = package.split(".")
            base = base[:len(base) - node.level + 1]
            target = ".".join(base + ([node.module] if node.module else []))
            names = [target] if node.module else [f"{target}.{a.name}" for a in node.names]
            out += [(t, id(node) in nested) for t in names]
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            mods = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module]
            out += [(m, id(node) in nested) for m in mods if m.startswith("airfoil_delay")]
    return out


MODULES = {_module(p): p for p in PACKAGE.rglob("*.py")}


def _graph():
    graph = {}
    for name, path in MODULES.items():
        deps = set()
        for target, _ in _imports(path):
            while target and target not in MODULES:  # `from . import x` names a module or an attribute
                target = target.rpartition(".")[0]
            if target and target != name:
                deps.add(target)
        graph[name] = deps
    return graph


def test_no_import_cycle():
    graph, state, stack = _graph(), {}, []

    def visit(m):
        state[m] = "open"
        stack.append(m)
        for d in graph[m]:
            if d.startswith(m + ".") or m.startswith(d + ".") and d == "airfoil_delay":
                continue  # a package and its own __init__
            if state.get(d) == "open":
                pytest.fail("import cycle: " + " -> ".join(stack[stack.index(d):] + [d]))
            if d not in state:
                visit(d)
        stack.pop()
        state[m] = "done"

    for m in graph:
        if m not in state:
            visit(m)


def test_the_core_never_imports_the_paper_layer():
    for name, path in MODULES.items():
        if not name.startswith("airfoil_delay.paper"):
            bad = [t for t, _ in _imports(path) if t.startswith("airfoil_delay.paper")]
            assert not bad, f"{name} imports {bad}"


def test_imports_at_module_top():
    inner = {name: [t for t, nested in _imports(path) if nested] for name, path in MODULES.items()}
    assert not any(inner.values()), {k: v for k, v in inner.items() if v}


def test_the_registry_lists_the_paper_and_its_results():
    paper = items("paper")
    assert len(paper) == 22
    # every published table is compared by exactly the rows of one item
    tables = {spec.table for _, spec in RESULTS.values()}
    assert {"table1", "table2", "table3", "table4", "table5", "table6", "table7", "table8",
            "table9", "table10", "table11", "text"} == tables
    assert list(registry.ITEMS) == [i.id for i in sorted(items(), key=lambda i: i.number)]


@pytest.mark.parametrize("result_id", sorted(RESULTS))
def test_rows_take_the_item_setting_as_their_defaults(result_id):
    """The paper's setting is declared once (in the item); the rows' function defaults agree."""
    it, spec = RESULTS[result_id]
    assert same_setting(spec.arguments(it.setting), spec.defaults())


@pytest.mark.parametrize("result_id", sorted(RESULTS))
def test_a_reference_argument_is_used(result_id):
    """No dead arguments: a rows function that takes ``reference`` gives other rows with it."""
    _, spec = RESULTS[result_id]
    if not spec.has_reference:
        with pytest.raises(ValueError, match="no independent method"):
            reproduce(result_id, reference=True)
        return
    source = inspect.getsource(spec.func)
    body = source.split('"""')[2] if source.count('"""') >= 2 else source
    assert "reference" in body, f"{spec.func.__name__} ignores its reference argument"


def test_notebook_variables_are_not_parameters():
    """In Jupyter, rerunning the run cell after later cells must not see their variables as
    parameters; a misspelt parameter (papermill -p Vinf 40) still is an error."""
    namespace = {"V": 31.0, "result": [1], "paths": ["figures/fig03.png"], "np": object()}
    assert parameters(namespace) == {"V": 31.0}
    with pytest.raises(ValueError, match="unknown parameter Vinf: 02_table02_lqr_v30.ipynb takes V"):
        run("table2", **parameters({"Vinf": 40}))


def test_importing_the_package_imports_none_of_its_heavy_dependencies():
    """``import airfoil_delay`` is lazy (SPEC 1): SciPy, python-control, SALib, matplotlib and
    dask load only when a name that needs them is used; every exported name still resolves."""
    code = ("import sys, airfoil_delay as a\n"
            "heavy = ('scipy', 'control', 'SALib', 'matplotlib', 'distributed', 'airfoil_delay.delay')\n"
            "print(sorted(m for m in heavy if m in sys.modules))\n"
            "a.delay_margin_exact\n"
            "print(sorted(m for m in heavy if m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split("\n")
    assert out[0] == "[]", out[0]
    assert "airfoil_delay.delay" in out[1] and "control" not in out[1] and "SALib" not in out[1], out[1]
    for name in airfoil_delay.__all__:
        assert getattr(airfoil_delay, name) is not None
    assert set(airfoil_delay.__all__) <= set(dir(airfoil_delay))
    with pytest.raises(AttributeError, match="no attribute 'tau_c'"):
        airfoil_delay.tau_c
