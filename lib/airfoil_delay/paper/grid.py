"""The frequency grid of the paper's hybrid tables, inferred from its own numbers.

Tables 3, 6, 9 and 11 print, besides tau_c and omega_c, the criterion of Eq. (27)
and the real parts Re(lambda(tau_-)), Re(lambda(tau_+)) of Eq. (26), which are read
at samples of a frequency grid the paper does not give. The real part of the
order-p eigenvalue along the frontier is nearly linear across a sign change, so a
printed pair (re_minus, re_plus) fixes the two samples that bracket it: their
distance is the grid step, in omega (a grid uniform in omega) or in tau (one
uniform in tau). :func:`implied_steps` computes both for every printed row; the
hypothesis that fits is the one whose implied step is the same on every row.

Measured (``grid_fit_table``): uniform in omega, with a step of 0.0139 rad/s in
Tables 3 and 6 (LQR) and 0.0222 rad/s in Tables 9 and 11 (pole placement); a grid
uniform in tau does not fit (its implied step varies by a factor of several). The
grid's origin cannot be recovered (no common origin fits the rows of Table 6), so
the regression compares the grid-read numbers with the range a grid of that step
can print whatever its origin (:func:`airfoil_delay.hybrid.grid_ranges`).
"""
import dataclasses
import functools
import math

import numpy as np
from scipy.optimize import brentq

from ..hybrid import along_frontier, critical_delay_hybrid, grid_ranges
from ..lqr import design_lqr, join_gain
from ..model import state_space
from ..system import DelaySystem
from .published import load_table, row_label

__all__ = ["PAPER_D_OMEGA", "STEP_SPREAD", "ImpliedStep", "printed_systems", "implied_steps",
           "grid_fit_table", "candidate_grid_fit", "explain_row", "misfits"]

#: The grid step (rad/s) each hybrid table implies, rounded to the precision the fit
#: supports (see :func:`grid_fit_table`).
PAPER_D_OMEGA = {"table3": 0.0139, "table6": 0.0139, "table9": 0.0222, "table11": 0.0222}

#: Relative uncertainty allowed on the step: the spread of the steps implied by the
#: well-determined rows of Table 6 (|re_plus - re_minus| >= 5e-4), rounded up.
STEP_SPREAD = 0.02

#: Candidate steps of the fit-quality table (rad/s), besides the fitted ones.
CANDIDATE_STEPS = (0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001)


@functools.lru_cache(maxsize=8)
def printed_systems(table):
    """``((label, A0, A1, order, published_row), ...)`` for the rows of a hybrid table.

    Tables 3 and 6 use the LQR design of case 1 at the row's speed; Tables 9 and 11
    the gains printed in Tables 8 and 10 (input data).
    """
    meta = load_table(table)
    out = []
    if table in ("table3", "table6"):
        for r in meta["rows"]:
            A0, A1 = design_lqr(float(r.get("V", 30.0)), 1).system
            out.append((row_label(meta, r), A0, A1, int(r["order"]), r))
    elif table in ("table9", "table11"):
        gains = {g["case"]: g for g in load_table("table8" if table == "table9" else "table10")["rows"]}
        for r in meta["rows"]:
            g = gains[r["case"]]
            A0, A1 = DelaySystem.closed_loop(*state_space(float(r["case"][:-1])), join_gain(g["f"], g["g"]))
            out.append((row_label(meta, r), A0, A1, int(r.get("order", 5)), r))
    else:
        raise ValueError(f"table must be one of {tuple(PAPER_D_OMEGA)}, got {table!r}")
    return tuple(out)


@functools.lru_cache(maxsize=8)
def _predictions(table):
    """``{label: prediction}``: the hybrid prediction of every printed row, on the table's step."""
    return {label: critical_delay_hybrid(A0, A1, order=order, d_omega=PAPER_D_OMEGA[table])
            for label, A0, A1, order, _ in printed_systems(table)}


@dataclasses.dataclass(frozen=True)
class ImpliedStep:
    """What one printed row of a hybrid table says about the grid.

    ``omega_star`` is the sign change whose refined criterion is nearest the printed
    one (the crossing the row describes); ``omega_minus``, ``omega_plus`` the
    frequencies where the real part equals the printed re_minus and re_plus (nan
    when it never does within 0.5 rad/s); ``d_omega`` and ``d_tau`` their distance
    in omega and in tau; ``n_crossings`` how many sign changes the order has.
    """

    table: str
    row: str
    order: int
    n_crossings: int
    omega_star: float
    criterion_refined: float
    criterion_printed: float
    omega_minus: float
    omega_plus: float
    d_omega: float
    d_tau: float
    span_printed: float


def _solve(curve, target, w0, half=0.5):
    """Frequency near ``w0`` where ``curve(w) = target`` (nan if not within ``half``)."""
    for span in (0.05, half):  # nearest root first
        ws = np.linspace(w0 - span, w0 + span, 401)
        f = curve(ws) - target
        k = np.nonzero(np.sign(f[1:]) != np.sign(f[:-1]))[0]
        if k.size:
            k = k[np.argmin(np.abs(ws[k] - w0))]
            return brentq(lambda w: curve(np.array([w]))[0] - target, ws[k], ws[k + 1], xtol=1e-13)
    return math.nan


def implied_steps(table):
    """:class:`ImpliedStep` for every printed row of ``table``."""
    out = []
    for label, A0, A1, order, pub in printed_systems(table):
        cands = _predictions(table)[label].candidates[order]
        if not cands:
            continue
        c = min(cands, key=lambda c: abs(c.criterion - pub["criterion"]))

        def re(w, c=c, A0=A0, A1=A1):
            return along_frontier(A0, A1, c, w)[1].real

        def tau(w, c=c, A0=A0, A1=A1):
            return along_frontier(A0, A1, c, np.atleast_1d(w))[0]

        wm = _solve(re, pub["re_minus"], c.omega_frontier)
        wp = _solve(re, pub["re_plus"], c.omega_frontier)
        d_tau = abs(tau(wp)[0] - tau(wm)[0]) if math.isfinite(wm + wp) else math.nan
        out.append(ImpliedStep(table, label, order, len(cands), c.omega_frontier, c.criterion,
                               pub["criterion"], wm, wp, abs(wp - wm), float(d_tau),
                               pub["re_plus"] - pub["re_minus"]))
    return out


def _robust(x):
    x = np.asarray([v for v in x if math.isfinite(v)])
    med = float(np.median(x))
    return med, float(np.median(np.abs(x - med)) / med), x.size


def grid_fit_table(tables=tuple(PAPER_D_OMEGA)):
    """Text: per table, the implied steps of both hypotheses and how constant they are.

    For each hypothesis (uniform in omega, uniform in tau): the median step over the
    rows and its relative median absolute deviation (MAD); a grid fits when the MAD
    is at the level of the printed rounding (about 1 %). Rows with a small printed
    span (|re_plus - re_minus| < 5e-4) are rounded too coarsely to weigh in.
    """
    lines = [f"{'table':<8} {'rows':>4}  {'d_omega median':>14} {'MAD':>6}   {'d_tau median':>12} {'MAD':>6}"
             "   adopted d_omega"]
    for t in tables:
        steps = [s for s in implied_steps(t) if abs(s.span_printed) >= 5e-4]
        mw, dw, n = _robust([s.d_omega for s in steps])
        mt, dt, _ = _robust([s.d_tau for s in steps])
        lines.append(f"{t:<8} {n:>4}  {mw:>14.5f} {100 * dw:>5.1f}%   {mt:>12.3e} {100 * dt:>5.1f}%"
                     f"   {PAPER_D_OMEGA[t]:.4f} rad/s")
    return "\n".join(lines)


def _pair_fits(ranges, pub, tol=5e-6):
    lo, hi = ranges["re_span"]
    span = pub["re_plus"] - pub["re_minus"]
    return (ranges["re_minus"][0] - tol <= pub["re_minus"] <= tol
            and -tol <= pub["re_plus"] <= ranges["re_plus"][1] + tol
            and lo - 2 * tol <= span <= hi + 2 * tol)


def candidate_grid_fit(tables=tuple(PAPER_D_OMEGA), steps=CANDIDATE_STEPS):
    """Text: for each candidate step, how many printed rows a grid of that step reproduces.

    A row is reproduced when some origin of a uniform grid of the step gives its
    printed (re_minus, re_plus) pair and its criterion (read at either bracketing
    sample), to within half a unit of the last printed digit.
    """
    header = "step (rad/s)  " + "  ".join(f"{t:>8}" for t in tables)
    lines = [header]
    systems = {t: printed_systems(t) for t in tables}
    preds = {(t, label): p for t in tables for label, p in _predictions(t).items()}
    all_steps = sorted(set(steps) | set(PAPER_D_OMEGA.values()), reverse=True)
    for h in all_steps:
        cells = []
        for t in tables:
            ok = 0
            for label, A0, A1, _, pub in systems[t]:
                p = preds[t, label]
                if p.candidate is None:
                    continue
                r = grid_ranges(A0, A1, p, d_omega=h, step_spread=STEP_SPREAD)
                lo, hi = r["criterion"]
                ok += bool(_pair_fits(r, pub) and lo - 5e-6 <= pub["criterion"] <= hi + 5e-6)
            cells.append(f"{ok:>3}/{len(systems[t]):<4}")
        mark = "  <- adopted" if h in PAPER_D_OMEGA.values() else ""
        lines.append(f"{h:>12.4f}  " + "  ".join(f"{c:>8}" for c in cells) + mark)
    return "\n".join(lines)


@functools.lru_cache(maxsize=8)
def _crossings(table):
    """Every sign change (all orders 3-6) of every row's system, with its grid ranges."""
    h = PAPER_D_OMEGA[table]
    out = []
    for label, A0, A1, order, _ in printed_systems(table):
        for p in (3, 4, 5, 6):
            pred = (_predictions(table)[label] if p == order else
                    critical_delay_hybrid(A0, A1, order=p, d_omega=h))
            for c in pred.candidates[p]:
                one = dataclasses.replace(pred, candidate=c)
                out.append((label, p, c, grid_ranges(A0, A1, one, step_spread=STEP_SPREAD)))
    return tuple(out)


def _fits(ranges, pub):
    lo, hi = ranges["criterion"]
    return _pair_fits(ranges, pub), lo - 5e-6 <= pub["criterion"] <= hi + 5e-6


def explain_row(table, label):
    """Text: where the grid-read numbers of a printed row come from, if anywhere.

    The row's printed (re_minus, re_plus) pair and criterion are tried against every
    sign change of every row of the same table (orders 3-6) on a grid of the
    table's step: the row's own crossing, another crossing of the same eigenvalue,
    or another row's crossing.
    """
    h = PAPER_D_OMEGA[table]
    pubs = {lab: pub for lab, _, _, _, pub in printed_systems(table)}
    pub = pubs[label]
    order = int(pub.get("order", 5))
    span = pub["re_plus"] - pub["re_minus"]
    cands = [(lab, p, c, r, *_fits(r, pub)) for lab, p, c, r in _crossings(table)]
    own = [x for x in cands if x[0] == label and x[1] == order]
    chosen = min(own, key=lambda x: x[2].criterion) if own else None
    head = (f"Read on a uniform frequency grid of step {h} rad/s (the step the other rows imply, "
            f"see airfoil_delay.paper.grid), the printed pair (re_minus, re_plus) = "
            f"({pub['re_minus']:.5f}, {pub['re_plus']:.5f}), span {span:.5f}, and criterion "
            f"{pub['criterion']:.5f}")
    if chosen is None:
        return head + " have no sign change of the row's own order to compare with."
    lo, hi = chosen[3]["re_span"]
    own_text = (f"the row's own sign change (order {order}, at {chosen[2].omega_frontier:.3f} rad/s) "
                f"allows a span in [{lo:.5f}, {hi:.5f}] and a criterion in "
                f"[{chosen[3]['criterion'][0]:.5f}, {chosen[3]['criterion'][1]:.5f}]")
    if chosen[4] and chosen[5]:
        return head + f" fit {own_text}."
    orders = {lab: int(r.get("order", 5)) for lab, r in pubs.items()}
    other_rows = [x for x in cands if x[0] != label and x[1] == orders[x[0]] and x[4] and x[5]]
    same_row = [x for x in own if x is not chosen and x[4]]

    def swapped(x):  # does row x[0] print, in turn, what this row's crossing gives?
        return _fits(chosen[3], pubs[x[0]]) == (True, True)

    if other_rows:
        lab, p, c, r = max(other_rows, key=swapped)[:4]
        text = (f" fit the sign change of row {lab} (order {p}, at {c.omega_frontier:.3f} rad/s, span "
                f"[{r['re_span'][0]:.5f}, {r['re_span'][1]:.5f}]), not this row's: {own_text}")
        if swapped((lab,)):
            text += (f". Row {lab} prints this row's values in turn: the criterion and real "
                     "parts of the two rows are swapped")
        return head + text + "."
    if same_row:
        c, r = same_row[0][2], same_row[0][3]
        crit_from = [x for x in own if x[5]]
        where = (f"; the printed criterion is the one of the sign change at "
                 f"{crit_from[0][2].omega_frontier:.3f} rad/s" if crit_from else "")
        return (head + f": the pair fits another sign change of the same order-{order} eigenvalue, "
                f"at {c.omega_frontier:.3f} rad/s (span [{r['re_span'][0]:.5f}, {r['re_span'][1]:.5f}])"
                f"{where}. The row mixes two points of the frontier; {own_text}.")
    step = next((s for s in implied_steps(table) if s.row == label), None)
    implied = (f"; the printed pair implies a step of {step.d_omega:.5f} rad/s at the row's crossing"
               if step is not None and math.isfinite(step.d_omega) else
               "; the real part never reaches the printed values within 0.5 rad/s of the crossing")
    return (head + f" fit no sign change of any row of {table}: {own_text}{implied}.")


def misfits(table):
    """Labels of the rows whose printed (re_minus, re_plus) pair or criterion no grid of the
    table's step reproduces at the row's own prediction."""
    out = []
    for label, A0, A1, _, pub in printed_systems(table):
        p = _predictions(table)[label]
        if p.candidate is None:
            out.append(label)
            continue
        pair, crit = _fits(grid_ranges(A0, A1, p, step_spread=STEP_SPREAD), pub)
        if not (pair and crit):
            out.append(label)
    return out
