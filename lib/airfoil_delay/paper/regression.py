"""Compare computed numbers with the published ones, against the errata.

Every published number falls in one class:

* **printed precision**: the computed value is within half a unit of its last
  printed digit;
* **tolerance**: the published number depends on something the paper does not
  give, and lies within the stated range of what it could be: the real parts of
  Eq. (26) and the criterion of Eq. (27), read on the paper's frequency grid
  (``rule="grid"``: the range a uniform grid of the step the paper's numbers imply
  can print, whatever its origin, :func:`airfoil_delay.hybrid.grid_ranges`), tau_c
  and omega_c read there when they miss the printed precision; the entries of the
  non-unique pole-placement gains of Tables 8 and 10 (``rule="family"``: the range
  of the entry over MATLAB-like placements of the same family, whose SVD bases are
  arbitrary); and approximate quotes of the text (``rule="around"``);
* **sign**: a statement of the text that is only a sign (Delta omega_c > 0);
* **erratum**: a disagreement listed in ``data/errata.json`` with published,
  computed and independent exact values and its evidence;
* **input**: Tables 1 and 7, the parameters the computation starts from (checked
  equal to the library's, not counted as reproduced).

Failing statuses: a disagreement not listed (``mismatch``), a listed one that now
agrees (``stale erratum``) or whose computed value moved (``drifted erratum``), and
a published number with nothing computed for it (``pending``). Errata are never
written by the tests; :mod:`airfoil_delay.paper.errata` rewrites them on request and
prints what changed.
"""
import dataclasses
import json
import math

import numpy as np

from .paths import errata_path, relative
from .published import flatten, load_table, published_numbers, row_label

__all__ = ["Check", "load_errata", "compare_rows", "format_checks", "FAILING", "CLASSES",
           "INPUT_TABLES", "tolerance", "count_classes", "fmt"]

#: Statuses that fail the regression test.
FAILING = ("mismatch", "stale erratum", "drifted erratum", "pending")

#: The classes every published number is counted in, in this order.
CLASSES = ("printed precision", "tolerance", "sign", "erratum", "input")

#: Published tables that are the computation's inputs, not results.
INPUT_TABLES = ("table1", "table7")

#: Columns read on the paper's (unstated) frequency grid: compared with the range of
#: the grid (``grid`` in the computed row) only.
GRID_COLUMNS = ("criterion", "re_minus", "re_plus")
#: Columns compared at printed precision first, then with the grid's range.
GRID_FALLBACK = ("tau_c", "omega_c")

#: Columns of a non-unique pole-placement gain: compared at printed precision, then with
#: the range of the entry over the gain's family (``family`` in the computed row).
FAMILY_COLUMNS = ("f", "g")

#: Quotes of the text compared otherwise than at printed precision, with why.
TEXT_RULES = {
    "fig7_tau_c_group_minus": ("around", 0.00125, "'around 0.0075 s and 0.0175 s': both centres are "
                               "multiples of 0.0025 s, so 'around' is read as half that step"),
    "fig7_tau_c_group_plus": ("around", 0.00125, "'around 0.0075 s and 0.0175 s': both centres are "
                              "multiples of 0.0025 s, so 'around' is read as half that step"),
    "fig7_sign_delta_omega_group_0075": ("sign", None, "a sign statement of the text"),
    "fig7_sign_delta_omega_group_0175": ("sign", None, "a sign statement of the text"),
    "sign_delta_omega_30plus": ("sign", None, "a sign statement of the text"),
    "sign_delta_omega_30minus": ("sign", None, "a sign statement of the text"),
}


def tolerance(decimals):
    """Half a unit of the last printed digit (with room for binary rounding)."""
    return 0.5 * 10.0 ** (-decimals) * (1 + 1e-9) + 1e-12


@dataclasses.dataclass(frozen=True)
class Check:
    """One published number against its computed value.

    ``status`` is ``match``, ``erratum`` (a listed disagreement that still holds),
    ``mismatch``, ``stale erratum``, ``drifted erratum`` or ``pending`` (nothing
    computed); ``rule`` says how it was compared (``precision``, ``grid``,
    ``around``, ``sign``) and ``note`` the range allowed when not at precision.
    """

    table: str
    key: str
    published: float
    computed: float
    decimals: int
    status: str
    erratum: dict = None
    rule: str = "precision"
    note: str = ""

    @property
    def difference(self):
        return self.computed - self.published

    @property
    def klass(self):
        """One of :data:`CLASSES` for a passing check, else the failing status."""
        if self.status == "erratum":
            return "erratum"
        if self.status != "match":
            return self.status
        if self.table in INPUT_TABLES:
            return "input"
        return {"precision": "printed precision", "sign": "sign"}.get(self.rule, "tolerance")


def load_errata():
    """The errata as ``{(table, key): entry}``."""
    path = errata_path()
    entries = json.loads(path.read_text(encoding="utf-8"))["errata"] if path.is_file() else []
    out = {}
    for e in entries:
        for field in ("table", "key", "published", "computed", "exact", "exact_method", "evidence"):
            if field not in e:
                raise ValueError(f"{relative(path)}: an erratum lacks {field!r}: {e}")
        out[(e["table"], e["key"])] = e
    return out


def _in(x, lo, hi, tol):
    return lo - tol <= x <= hi + tol


def _grid_verdict(column, pub, grid, decimals):
    """Whether published ``pub[column]`` is one the grid can print; and the range, as text."""
    if grid is None or column not in grid:
        return False, "no grid range (the prediction has no frontier crossing)"
    lo, hi = grid[column]
    tol = tolerance(decimals)
    ok = _in(pub[column], lo, hi, tol)
    note = f"[{lo:.{decimals + 1}f}, {hi:.{decimals + 1}f}]"
    if column in ("re_minus", "re_plus") and "re_span" in grid:  # the pair must fit jointly
        s_lo, s_hi = grid["re_span"]
        ok = ok and _in(pub["re_plus"] - pub["re_minus"], s_lo, s_hi, 2 * tol)
        note += f", pair span re_plus - re_minus in [{s_lo:.{decimals + 1}f}, {s_hi:.{decimals + 1}f}]"
    return ok, note


def _equal(a, b, decimals, rule="precision", tol=None):
    """Whether computed ``a`` agrees with published ``b`` under ``rule``."""
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    if rule == "sign":
        return np.sign(a) == np.sign(b)
    if math.isinf(a) or math.isinf(b):
        return a == b
    return abs(a - b) <= (tolerance(decimals) if tol is None else tol)


def _same_computed(c, listed, decimals):
    """Whether today's computed value is the one an erratum lists (nan listed as null)."""
    if listed is None:
        return math.isnan(c)
    return not math.isnan(c) and abs(c - listed) <= tolerance(decimals + 3)


def compare_rows(table, rows, errata=None):
    """Check every published number of ``table`` against computed ``rows``.

    Computed rows of the hybrid tables may carry ``grid``, the ranges of
    :func:`airfoil_delay.hybrid.grid_ranges` at the paper's grid step.
    Published numbers with no computed counterpart are ``pending``.

    Returns
    -------
    list of Check
    """
    errata = load_errata() if errata is None else errata
    meta = load_table(table)
    computed = flatten(meta, rows)
    pub_rows = {row_label(meta, r): r for r in meta["rows"]}
    grids = {row_label(meta, r): r.get("grid") for r in rows}
    families = {row_label(meta, r): r.get("family") for r in rows}
    checks = []
    for key, num in published_numbers(table).items():
        e = errata.get((table, key))
        if key not in computed:
            checks.append(Check(table, key, num.value, math.nan, num.decimals, "pending", e))
            continue
        c = computed[key][0]
        label, _, column = key.rpartition(" | ")
        rule, note = "precision", ""
        if table == "text" and label in TEXT_RULES:
            rule, tol, note = TEXT_RULES[label]
            ok = _equal(c, num.value, num.decimals, rule, tol)
            if rule == "around":
                note = f"within {tol:g} ({note})"
        elif column in GRID_COLUMNS:
            rule = "grid"
            ok, note = _grid_verdict(column, pub_rows[label], grids.get(label), num.decimals)
        else:
            ok = _equal(c, num.value, num.decimals)
            if not ok and column in GRID_FALLBACK and grids.get(label):
                ok, note = _grid_verdict(column, pub_rows[label], grids[label], num.decimals)
                rule = "grid" if ok else "precision"
            elif not ok and column.split("[")[0] in FAMILY_COLUMNS and families.get(label):
                lo, hi = families[label][column]
                ok = _in(num.value, lo, hi, tolerance(num.decimals))
                rule, note = ("family", f"[{lo:.{num.decimals}f}, {hi:.{num.decimals}f}]") if ok \
                    else ("precision", "")
        if ok:
            status = "stale erratum" if e else "match"
        elif e is None:
            status = "mismatch"
        elif _same_computed(c, e["computed"], num.decimals):
            status = "erratum"
        else:
            status = "drifted erratum"
        checks.append(Check(table, key, num.value, c, num.decimals, status, e, rule, note))
    return checks


def count_classes(checks):
    """``{class: count}`` over :data:`CLASSES`, then any failing status present."""
    counts = {k: 0 for k in CLASSES}
    for c in checks:
        counts[c.klass] = counts.get(c.klass, 0) + 1
    return counts


def fmt(x, d):
    return "-" if math.isnan(x) else f"{x:.{d}f}"


def _summary(counts):
    total = sum(counts.values())
    parts = [f"{counts[k]} {k}" for k in CLASSES if counts.get(k)]
    parts += [f"{n} {k}" for k, n in counts.items() if k not in CLASSES and n]
    return f"{total} published numbers: " + ", ".join(parts)


def format_checks(checks, show="differences"):
    """Counts by class, then a line per number (``show="all"``) or per number not
    matched at printed precision.

    Numbers are printed at the paper's precision; the difference at two digits more.
    """
    lines = [_summary(count_classes(checks))]
    listed = checks if show == "all" else [c for c in checks
                                           if c.klass not in ("printed precision", "input")]
    if listed:
        width = max(len(c.key) for c in listed)
        lines.append(f"{'number':<{width}}  {'published':>10}  {'computed':>10}  {'difference':>11}  class")
        for c in listed:
            diff = "-" if math.isnan(c.difference) else f"{c.difference:+.{c.decimals + 2}f}"
            tag = "" if c.rule == "precision" else f" ({c.rule}{': ' + c.note if c.note else ''})"
            lines.append(f"{c.key:<{width}}  {fmt(c.published, c.decimals):>10}  "
                         f"{fmt(c.computed, c.decimals):>10}  {diff:>11}  {c.klass}{tag}")
    return "\n".join(lines)
