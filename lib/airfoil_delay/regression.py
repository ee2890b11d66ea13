"""Compare computed numbers with the published ones, against the errata.

A computed number *matches* when it is within half a unit of the last printed
digit of the published one. A number that does not match must be listed in
``data/errata.json`` with the published value, the computed value, an exact value
from an independent method and the evidence; an erratum whose number now matches
is *stale*, and one whose computed value has moved is *drifted*. Both fail the
regression test, as does any unlisted mismatch.
"""
import dataclasses
import json
import math

import numpy as np

from .paths import computed_dir, errata_path, relative
from .published import flatten, load_table, published_numbers, table_ids

__all__ = ["Check", "load_errata", "compare_rows", "format_checks", "FAILING", "tolerance",
           "report", "RESULT_TITLES"]

#: Statuses that fail the regression test.
FAILING = ("mismatch", "stale erratum", "drifted erratum")

#: Columns compared for what the method uses them for, not at printed precision,
#: because their printed values depend on the paper's frequency grid, which it does
#: not give: re_minus and re_plus are real parts at the two grid samples bracketing
#: the sign change (so only their signs, Eq. 26, are meaningful), and the criterion
#: of Eq. (27) is evaluated at a grid sample. The paper itself prints different
#: values for the same case (V = 30 m/s, order 6: criterion 0.00144 and
#: re_minus -0.00131 in Table 3, 0.00143 and -0.00054 in Table 6).
QUALITATIVE = {
    "re_minus": ("sign", "negative, as Eq. (26) requires"),
    "re_plus": ("sign", "positive, as Eq. (26) requires"),
    "criterion": ("eps", "on the same side of eps = 1e-2 (Eq. 27)"),
}
EPS = 1e-2


def tolerance(decimals):
    """Half a unit of the last printed digit (with room for binary rounding)."""
    return 0.5 * 10.0 ** (-decimals) * (1 + 1e-9) + 1e-12


@dataclasses.dataclass(frozen=True)
class Check:
    """One published number against its computed value.

    ``status`` is ``match``, ``erratum`` (a listed disagreement that still holds),
    ``mismatch``, ``stale erratum``, ``drifted erratum`` or ``pending`` (not computed).
    """

    table: str
    key: str
    published: float
    computed: float
    decimals: int
    status: str
    erratum: dict = None
    rule: str = "precision"

    @property
    def difference(self):
        return self.computed - self.published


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


def _rule(key):
    column = key.rsplit(" | ", 1)[-1]
    return QUALITATIVE.get(column, ("precision",))[0]


def _equal(a, b, decimals, rule="precision"):
    """Whether computed ``a`` agrees with published ``b`` under ``rule``."""
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    if rule == "sign":
        return np.sign(a) == np.sign(b)
    if rule == "eps":
        return (a < EPS) == (b < EPS)
    if math.isinf(a) or math.isinf(b):
        return a == b
    return abs(a - b) <= tolerance(decimals)


def _same_computed(c, listed, decimals):
    """Whether today's computed value is the one an erratum lists (nan listed as null)."""
    if listed is None:
        return math.isnan(c)
    return not math.isnan(c) and abs(c - listed) <= tolerance(decimals + 2)


def compare_rows(table, rows, errata=None):
    """Check every published number of ``table`` against computed ``rows``.

    Published numbers with no computed counterpart are ``pending``.

    Returns
    -------
    list of Check
    """
    errata = load_errata() if errata is None else errata
    computed = flatten(load_table(table), rows)
    checks = []
    for key, num in published_numbers(table).items():
        e = errata.get((table, key))
        if key not in computed:
            checks.append(Check(table, key, num.value, math.nan, num.decimals, "pending", e))
            continue
        c = computed[key][0]
        rule = _rule(key) if table != "text" else "precision"
        if _equal(c, num.value, num.decimals, rule):
            status = "stale erratum" if e else "match"
        elif e is None:
            status = "mismatch"
        elif _same_computed(c, e["computed"], num.decimals):
            status = "erratum"
        else:
            status = "drifted erratum"
        checks.append(Check(table, key, num.value, c, num.decimals, status, e, rule))
    return checks


def _fmt(x, d):
    return "-" if math.isnan(x) else f"{x:.{d}f}"


def format_checks(checks, show="differences"):
    """Counts by status, then a line per number (``show="all"``) or per difference.

    Numbers are printed at the paper's precision; the difference at two digits more.
    """
    counts = {}
    for c in checks:
        counts[c.status] = counts.get(c.status, 0) + 1
    done = [c for c in checks if c.status != "pending"]
    agree = sum(c.status == "match" for c in done)
    qual = sum(c.status == "match" and c.rule != "precision" for c in done)
    lines = [f"{agree} of {len(done)} published numbers match at printed precision"
             + (f" ({qual} of them, grid-dependent, by sign or side of eps)" if qual else "")
             + "".join(f"; {n} {s}" for s, n in sorted(counts.items()) if s != "match")]
    listed = checks if show == "all" else [c for c in checks if c.status not in ("match", "pending")]
    if listed:
        width = max(len(c.key) for c in listed)
        lines.append(f"{'number':<{width}}  {'published':>10}  {'computed':>10}  {'difference':>11}  status")
        for c in listed:
            diff = "-" if math.isnan(c.difference) else f"{c.difference:+.{c.decimals + 2}f}"
            tag = "" if c.rule == "precision" else f" ({c.rule})"
            lines.append(f"{c.key:<{width}}  {_fmt(c.published, c.decimals):>10}  "
                         f"{_fmt(c.computed, c.decimals):>10}  {diff:>11}  {c.status}{tag}")
    return "\n".join(lines)


#: What each result of the paper is, in paper order, for the report and README.
RESULT_TITLES = {
    "fig2": "Fig. 2: uncontrolled airfoil, real parts and frequencies versus V",
    "table2": "Table 2: LQR at V = 30 m/s, poles and gains",
    "table3": "Table 3: tau_c by Taylor order 3-6 at V = 30 m/s",
    "fig3": "Fig. 3: tau(omega) and Taylor branches at V = 30 m/s",
    "fig4": "Fig. 4: time responses around tau_c, LQR, V = 30 m/s",
    "fig5": "Fig. 5: the two primary eigenvalues versus tau",
    "table4": "Table 4: LQR gains f and g, V = 25-60 m/s",
    "table5": "Table 5: uncontrolled and LQR poles, V = 25-60 m/s",
    "table6": "Table 6: tau_c and omega_c with LQR, V = 25-60 m/s",
    "table7": "Table 7: the four Q, R weightings",
    "fig6": "Fig. 6: poles and (tau_c, omega_c) for the four weightings",
    "fig7": "Fig. 7: pole placement, 100 perturbations, tau_c and delta omega_c",
    "fig8": "Fig. 8: correlation r_ab of the 100 gains",
    "table8": "Table 8: pole placement gains of cases 30+ and 30-",
    "table9": "Table 9: tau_c by order for cases 30+ and 30-",
    "fig9": "Fig. 9: tau(omega) and Taylor branches for 30+ and 30-",
    "fig10": "Fig. 10: modes I and II versus tau for 30+ and 30-",
    "fig11": "Fig. 11: time responses around tau_c for 30+ and 30-",
    "fig12": "Fig. 12: (tau_c, omega_c) and correlation, V = 25-35 m/s",
    "table10": "Table 10: pole placement gains, V = 25-35 m/s",
    "table11": "Table 11: tau_c and omega_c with pole placement, V = 25-35 m/s",
    "fig13": "Fig. 13: parametric study, 15,000 cases",
}


def _saved_checks(errata):
    """Checks of every published number against what the notebooks saved."""
    by_table = {}
    folder = computed_dir()
    for path in sorted(folder.glob("*.json")):
        body = json.loads(path.read_text(encoding="utf-8"))
        if body.get("paper_setting") and "table" in body:  # flatten() reads null as inf
            by_table.setdefault(body["table"], []).extend(body["rows"])
    out = {}
    for t in table_ids():
        out[t] = compare_rows(t, by_table.get(t, []), errata)
    return out


def report():
    """Markdown report: per published table, how many numbers match, and which do not.

    Built from what the notebooks saved in ``data/computed`` (run ``make figures``).
    """
    errata = load_errata()
    lines = ["# Reproduction report", "",
             "Generated by `make figures` from `data/computed/` (what the notebooks computed) "
             "and `data/published/` (the paper's numbers); do not edit by hand.", "",
             "A number matches when it is within half a unit of its last printed digit. "
             "Errata are the disagreements listed, with evidence, in `data/errata.json`.", "",
             "| published table | numbers | computed | match | errata | failing |",
             "|---|---:|---:|---:|---:|---:|"]
    all_checks = _saved_checks(errata)
    for t, checks in all_checks.items():
        meta = load_table(t)
        done = [c for c in checks if c.status != "pending"]
        lines.append(f"| {meta['title']} | {len(checks)} | {len(done)} | "
                     f"{sum(c.status == 'match' for c in done)} | "
                     f"{sum(c.status == 'erratum' for c in done)} | "
                     f"{sum(c.status in FAILING for c in done)} |")
    lines += ["", "## Disagreements", ""]
    bad = [c for checks in all_checks.values() for c in checks if c.status not in ("match", "pending")]
    if not bad:
        lines.append("None.")
    else:
        lines += ["| table | number | published | computed | exact (independent) | status |",
                  "|---|---|---:|---:|---:|---|"]
        for c in bad:
            exact = c.erratum["exact"] if c.erratum else "-"
            key = c.key.replace("|", "\\|")  # a bare '|' would split the Markdown cell
            lines.append(f"| {c.table} | `{key}` | {_fmt(c.published, c.decimals)} | "
                         f"{_fmt(c.computed, c.decimals + 3)} | {exact} | {c.status} |")
        lines += ["", "## Evidence", ""]
        groups = {}  # one paragraph per distinct piece of evidence
        for c in bad:
            if c.erratum:
                text = f"({c.erratum['exact_method']}) {c.erratum['evidence']}"
                text = text if "Not unique by construction" not in text else text.split(": correlation")[0]
                groups.setdefault((c.table, text), []).append(c.key)
        for (table, text), keys in groups.items():
            shown = ", ".join(f"`{k}`" for k in keys[:6]) + (f" and {len(keys) - 6} more" if len(keys) > 6 else "")
            lines.append(f"- **{table}**, {shown}: {text}")
    return "\n".join(lines) + "\n"


def main():  # pragma: no cover - exercised by make figures
    path = computed_dir() / "reproduction.md"
    path.write_text(report(), encoding="utf-8")
    print(f"wrote {relative(path)}")


if __name__ == "__main__":  # pragma: no cover
    main()
