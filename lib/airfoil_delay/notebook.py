"""A notebook's run: its parameters checked, and whether they are the paper's.

Every notebook calls ``run_setting("<its file name>", globals())`` in the cell right
after its ``parameters`` cell. The paper's values are that cell's own as stored in
the notebook file (its defaults), so they are written once; the namespace holds the
values of the run (papermill's ``-p``/``-y`` override them). A parameter papermill
injects that the notebook does not know is refused (papermill itself only warns and
runs the paper's setting), and a run is the paper's when every parameter equals its
default numerically (``30 == 30.0``; an ``airfoil`` dict equal to Table 1 field by
field, ``{"m": 2.049}`` included).
"""
import ast
import dataclasses
import json
from pathlib import Path

from .parameters import AirfoilParameters
from .paths import project_root

__all__ = ["Run", "run_setting", "same_setting"]

@dataclasses.dataclass(frozen=True)
class Run:
    """The parameters of one notebook run.

    Attributes
    ----------
    values : dict
        Every parameter, as run.
    defaults : dict
        The paper's values (the parameters cell).
    paper : bool
        Whether ``values`` is the paper's setting.
    """

    values: dict
    defaults: dict
    paper: bool

    def __str__(self):
        if self.paper:
            return "The paper's setting: outputs go to figures/ and data/computed/."
        changed = ", ".join(f"{k} = {self.values[k]!r} (paper: {self.defaults[k]!r})"
                            for k in self.defaults if not same_setting({k: self.values[k]},
                                                                        {k: self.defaults[k]}))
        return (f"Not the paper's setting ({changed}): outputs go to build/custom/, and the "
                "text of this notebook describes the paper's setting only.")


def _same(a, b):
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return a == b
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    return a == b


def same_setting(values, defaults):
    """Whether ``values`` is the setting ``defaults``, numerically, Table 1 resolved."""
    if values.keys() != defaults.keys():
        return False
    for k in defaults:
        a, b = values[k], defaults[k]
        if k == "airfoil" and isinstance(a, dict) and isinstance(b, dict):
            if AirfoilParameters(**a) != AirfoilParameters(**b):
                return False
        elif not _same(a, b):
            return False
    return True


def _assignments(source):
    """``{name: value}`` of the literal assignments ``name = literal`` of a cell."""
    out = {}
    for node in ast.parse(source).body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1 \
                and isinstance(node.targets[0], ast.Name):
            try:
                out[node.targets[0].id] = ast.literal_eval(node.value)
            except ValueError:
                raise ValueError(f"the parameter {node.targets[0].id} must be a literal value") from None
    return out


def _bound_names(source):
    """Every name a cell binds (assignments, loops, imports, definitions)."""
    names = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            names.add(node.id)
        elif isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names.update((a.asname or a.name).split(".")[0] for a in node.names)
    return names


_LITERAL = (bool, int, float, str, list, tuple, dict, type(None))


def run_setting(notebook, namespace):
    """The run's parameters, checked; call it in the cell right after the parameters cell.

    Parameters
    ----------
    notebook : str
        The notebook's file name in ``notebooks/``.
    namespace : dict
        The notebook's ``globals()``.

    Returns
    -------
    Run

    Raises
    ------
    ValueError
        If the notebook has no parameters cell, or the namespace holds a parameter
        that no cell of the notebook defines (a misspelt ``-p``).
    """
    # The kernel runs in the notebook's folder (papermill --cwd, nbval, Jupyter); else the
    # companion's notebooks/ (of $AIRFOIL_DELAY_ROOT, or of the checkout installed).
    places = [Path.cwd(), project_root() / "notebooks", Path(__file__).resolve().parents[2] / "notebooks"]
    path = next((p / notebook for p in places if (p / notebook).is_file()), None)
    if path is None:
        raise ValueError(f"no notebook {notebook!r} in the working folder or notebooks/")
    cells = [c for c in json.loads(path.read_text(encoding="utf-8"))["cells"]
             if c["cell_type"] == "code"]
    source = ["".join(c["source"]) for c in cells]
    tagged = [s for c, s in zip(cells, source) if "parameters" in c.get("metadata", {}).get("tags", [])]
    if len(tagged) != 1:
        raise ValueError(f"{notebook} must have exactly one cell tagged 'parameters'")
    defaults = _assignments(tagged[0])
    bound = set().union(*(_bound_names(s) for s in source))
    unknown = sorted(k for k, v in namespace.items()
                     if not k.startswith("_") and k not in ("In", "Out") and k not in bound
                     and isinstance(v, _LITERAL))
    if unknown:
        raise ValueError(f"unknown parameter{'s' if len(unknown) > 1 else ''} {', '.join(unknown)}: "
                         f"{notebook} takes {', '.join(defaults)}")
    values = {k: namespace[k] for k in defaults}
    return Run(values, defaults, same_setting(values, defaults))
