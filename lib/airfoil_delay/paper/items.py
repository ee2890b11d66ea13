"""What one item of the paper is (:class:`Item`), and one run of it (:class:`Run`).

An item is a figure, a table, a supplement or an extension: one notebook. It is
declared once, in the module of its section of the paper, with everything that
belongs to it — its title, its notebook, the paper's setting, how it is computed,
which published rows it gives (:class:`Rows`), how it is drawn and what it prints.
:func:`airfoil_delay.paper.registry.run` makes a :class:`Run` of it, which alone
decides whether its setting is the paper's.
"""
import copy
import dataclasses
import functools
import hashlib
import json
import re

from .figures import save as save_figure
from .paths import custom_dir, output_dir, relative, write_atomic
from .results import Result, Rows, round_sig, same_setting

__all__ = ["Item", "Rows", "Run", "KINDS"]

#: Kinds of item: the paper's own (``figure``, ``table``), companions of them that
#: the paper does not print (``supplement``) and questions beyond it (``extension``;
#: numbered from 30, exempt from the paper's counts).
KINDS = ("figure", "table", "supplement", "extension")


@dataclasses.dataclass(frozen=True)
class Item:
    """One figure, table, supplement or extension, declared once.

    Attributes
    ----------
    id : str
        ``"fig3"``, ``"table6"``, ``"supplement_grid"``, ``"ext_..."``.
    number : int
        Its notebook's number (paper order; extensions from 30).
    title : str
        As the notebook's heading says it.
    kind : str
        One of :data:`KINDS`.
    section : str
        The section of the paper it belongs to (``"4.1"``).
    notebook : str
        File name in ``notebooks/``.
    setting : dict
        The paper's setting: the notebook's parameters and their values.
    compute : callable, optional
        ``compute(**setting)`` -> the item's data object, computed once per run.
    results : dict
        ``{result id: Rows}``: the published rows it gives, in the order saved.
    figures : dict
        ``{file name: draw(run) -> Figure}``.
    texts : dict
        ``{name: text(run) -> str}``: what the notebook prints besides.
    numbers : callable, optional
        ``numbers(run) -> rows``: what an item without published rows (an extension)
        saves in ``data/computed/<id>.json``.
    """

    id: str
    number: int
    title: str
    kind: str
    section: str
    notebook: str
    setting: dict
    compute: object = None
    results: dict = dataclasses.field(default_factory=dict)
    figures: dict = dataclasses.field(default_factory=dict)
    texts: dict = dataclasses.field(default_factory=dict)
    numbers: object = None

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"{self.id}: kind must be one of {KINDS}, got {self.kind!r}")
        if (self.kind == "extension") != (self.number >= 30):
            raise ValueError(f"{self.id}: extensions are numbered from 30, and only they")
        if not self.notebook.startswith(f"{self.number:02d}_") or not self.notebook.endswith(".ipynb"):
            raise ValueError(f"{self.id}: notebook {self.notebook!r} must be named "
                             f"'{self.number:02d}_<name>.ipynb'")

    @property
    def paper(self):
        """Whether the item is one of the paper's own results (a figure or a table)."""
        return self.kind in ("figure", "table")


@dataclasses.dataclass(frozen=True, eq=False)
class Run:
    """One run of an item: its setting, and whether that is the paper's.

    Attributes
    ----------
    item : Item
    values : dict
        Every parameter, as run.
    paper : bool
        Whether ``values`` is the item's paper setting (:func:`same_setting`):
        only then are its numbers compared with the paper's and its outputs written
        to ``figures/`` and ``data/computed/`` (else to ``build/custom/``).
    """

    item: Item
    values: dict
    paper: bool
    output: str = ""

    def changed(self):
        """``{name: value}`` of the parameters that differ from the paper's."""
        defaults = self.item.setting
        return {k: self.values[k] for k in defaults
                if not same_setting({k: self.values[k]}, {k: defaults[k]})}

    @functools.cached_property
    def folder_name(self):
        """The run's folder under ``build/custom``: ``output`` if given, else the notebook's
        name and the changed parameters (``09_table06_hybrid_lqr_speeds-V_max=80``)."""
        if self.output:
            return self.output
        parts = [f"{k}={_short(v)}" for k, v in self.changed().items()]
        name = re.sub(r"[^A-Za-z0-9._=+,-]", "_", "-".join([self.item.notebook.removesuffix(".ipynb"), *parts]))
        if len(name) > 100:
            text = json.dumps(self.changed(), sort_keys=True, default=str)
            name = name[:88] + "-" + hashlib.sha256(text.encode()).hexdigest()[:10]
        return name

    @property
    def folder(self):
        """Where a run off the paper's setting writes everything (None for the paper's):
        ``build/custom/<folder_name>/``, with ``setting.json`` saying what was run."""
        if self.paper:
            return None
        folder = custom_dir(self.folder_name)
        record = {"item": self.item.id, "notebook": self.item.notebook, "changed": self.changed(),
                  "setting": self.values, "paper_setting": self.item.setting}
        write_atomic(folder / "setting.json", json.dumps(record, indent=1, default=str) + "\n")
        return folder

    def __str__(self):
        if self.paper:
            return "The paper's setting: outputs go to figures/ and data/computed/."
        defaults = self.item.setting
        changed = ", ".join(f"{k} = {v!r} (paper: {defaults[k]!r})" for k, v in self.changed().items())
        return (f"Not the paper's setting ({changed}): outputs go to build/custom/{self.folder_name}/, "
                "with setting.json; the text of this notebook describes the paper's setting only.")

    @functools.cached_property
    def data(self):
        """The item's data object (``item.compute``), computed once."""
        if self.item.compute is None:
            raise ValueError(f"{self.item.id} has no data object of its own")
        return self.item.compute(**self.values)

    def result(self, result_id=None, reference=False, **override):
        """The rows of ``result_id`` (default: the item's first) as a :class:`Result`.

        ``override`` changes arguments of the rows' function for a view beside the
        paper's (e.g. ``gains="own"``); the result is then not the paper's setting.
        """
        results = self.item.results
        if result_id is None:
            if not results:
                raise ValueError(f"{self.item.id} gives no published rows")
            result_id = next(iter(results))
        if result_id not in results:
            raise ValueError(f"{self.item.id} gives {', '.join(results) or 'no rows'}, "
                             f"not {result_id!r}")
        spec = results[result_id]
        defaults = spec.arguments(self.item.setting)
        setting = spec.arguments(self.values, **override)
        if reference and not spec.has_reference:
            raise ValueError(f"{result_id} has no independent method to recompute it by")
        paper = self.paper and not reference and same_setting(setting, defaults)
        result = _result(result_id, spec, setting, paper, reference)
        if not paper:
            result.folder = self.folder
        return result

    def figure(self, name=None):
        """Draw the item's figure ``name`` (default: its first) and save it (PNG);
        return its path (a ``SavedFigure`` with the ``fingerprint`` of its data)."""
        figures = self.item.figures
        name = next(iter(figures)) if name is None and figures else name
        if name not in figures:
            raise ValueError(f"{self.item.id} draws {', '.join(figures) or 'no figure'}, not {name!r}")
        return save_figure(figures[name](self), name, self.paper, self.values, self.folder)

    def save(self):
        """Save every result (``<result id>.json``) and the item's own numbers
        (``<id>.json``); return the paths written, relative to the project root."""
        paths = [self.result(rid).save() for rid in self.item.results]
        if self.item.numbers is not None:
            folder = output_dir("computed", self.paper, {"id": self.item.id, **self.values}, self.folder)
            body = {"id": self.item.id, "setting": round_sig(self.item.setting if self.paper else self.values),
                    "paper_setting": self.paper, "rows": round_sig(self.item.numbers(self))}
            paths.append(relative(write_atomic(folder / f"{self.item.id}.json",
                                               json.dumps(body, indent=1) + "\n")))
        return paths

    def text(self, name="summary"):
        """What the item prints under ``name`` (see ``Item.texts``)."""
        if name not in self.item.texts:
            raise ValueError(f"{self.item.id} prints {', '.join(self.item.texts) or 'nothing'}, "
                             f"not {name!r}")
        return self.item.texts[name](self)


def _short(value):
    """A parameter value as a short piece of a folder name."""
    if isinstance(value, dict):
        if "name" in value:
            return str(value["name"])
        return ",".join(f"{k}={_short(v)}" for k, v in value.items()) or "default"
    if isinstance(value, (list, tuple)):
        return ",".join(_short(v) for v in value)
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


@functools.lru_cache(maxsize=256)
def _cached(func, key, reference):
    return func(**_thaw(key), **({"reference": True} if reference else {}))


def _freeze(x):
    if isinstance(x, dict):
        return ("__dict__", tuple(sorted((k, _freeze(v)) for k, v in x.items())))
    if isinstance(x, (list, tuple, range)):
        return ("__seq__", tuple(_freeze(v) for v in x))
    return x


def _thaw(x):
    if isinstance(x, tuple) and len(x) == 2 and x[0] == "__dict__":
        return {k: _thaw(v) for k, v in x[1]}
    if isinstance(x, tuple) and len(x) == 2 and x[0] == "__seq__":
        return [_thaw(v) for v in x[1]]
    return x


def _result(result_id, spec, setting, paper, reference):
    """A :class:`Result` of ``spec`` (rows cached per setting: runs share them)."""
    key = _freeze(setting)
    try:
        hash(key)
    except TypeError:  # an unhashable argument (an AirfoilParameters is hashable)
        rows = spec.func(**setting, **({"reference": True} if reference else {}))
    else:
        rows = copy.deepcopy(_cached(spec.func, key, reference))
    return Result(result_id, spec.table, rows, setting, paper, spec.defaults(), spec)
