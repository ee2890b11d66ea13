"""One function per reproduced result, returning rows shaped like the paper's table.

Each function takes the parameters a notebook exposes (speed, weighting, airfoil)
with the paper's values as defaults. :func:`reproduce` runs one and wraps it in a
:class:`Result` that prints the table at the paper's precision, compares it with
the published numbers (only in the paper's setting) and saves it.

``reference=True`` recomputes the same rows with the independent methods of
:mod:`airfoil_delay.reference`; the errata quote those values as "exact".
"""
import dataclasses
import functools
import inspect
import json
import math

import numpy as np
from scipy.optimize import brentq

from . import reference as ref
from .delay import delay_margin_exact
from .hybrid import critical_delay_hybrid, grid_ranges
from .lqr import LQR_CASES, design_lqr, join_gain, split_gain
from .model import eigenvalues, flutter_speed, frequency_crossing, state_space
from .paper_grid import PAPER_D_OMEGA, STEP_SPREAD
from .parameters import AirfoilParameters
from .paths import output_dir, relative, write_atomic
from .placement import (
    correlation_matrix,
    family_agreement,
    paper_poles,
    place_knv0,
    placement_families,
)
from .published import load_table
from .regression import compare_rows, format_checks
from .studies import (
    fig5_data,
    lqr_delay_system,
    perturbation_data,
    placement_delay_system,
    progress,
    response_data,
)
from .tables import render, render_versus
from .tracking import match_to

__all__ = ["Result", "reproduce", "RESULTS", "ISSUE_OF", "placement_gains", "family_members",
           "own_placement_rows", "Fig12Data", "fig12_data"]

PAPER_SPEEDS = tuple(range(25, 61))


def _pair(z):
    return [float(np.real(z)), float(abs(np.imag(z)))]


def _airfoil(airfoil):
    if airfoil is None or isinstance(airfoil, AirfoilParameters):
        return airfoil or AirfoilParameters()
    if isinstance(airfoil, dict):
        return AirfoilParameters(**airfoil)
    raise ValueError("airfoil must be None, a dict of Table 1 fields or an AirfoilParameters")


def _lqr_row(V, weighting, params, reference):
    d = design_lqr(V, weighting, params)
    f, g = d.f, d.g
    lam_u, lam_c = d.lambda_uncontrolled, d.lambda_controlled
    if reference:
        G = ref.lqr_gain_hamiltonian(d.A, d.B, d.Q, d.R)
        f, g = G[:, 2:].T, G[:, :2].T
        up = lambda z: z[z.imag > 0]  # noqa: E731 - the labels come from the library
        lam_u = match_to(lam_u, up(ref.eigenvalues_quartic(V, params)))
        lam_c = match_to(lam_c, up(ref.closed_loop_quartic(V, f, g, params)))
    return {"V": float(V), "lambda12_uncontrolled": _pair(lam_u[0]), "lambda34_uncontrolled": _pair(lam_u[1]),
            "lambda12_controlled": _pair(lam_c[0]), "lambda34_controlled": _pair(lam_c[1]),
            "f": f.tolist(), "g": g.tolist()}


def table1(airfoil=None, reference=False):
    """Table 1: the airfoil parameters in use (with the derived x_alpha, I_alpha)."""
    p = _airfoil(airfoil)
    return [{k: v for k, v in p.as_dict().items()}]


def table2(V=30.0, weighting=1, airfoil=None, reference=False):
    """Table 2: uncontrolled and LQR poles, f and g at one speed (Eqs. 12-15)."""
    return [_lqr_row(V, weighting, _airfoil(airfoil), reference)]


def table4(speeds=PAPER_SPEEDS, weighting=1, airfoil=None, reference=False):
    """Table 4: LQR gains f and g over speeds."""
    p = _airfoil(airfoil)
    return [{k: r[k] for k in ("V", "f", "g")}
            for r in (_lqr_row(V, weighting, p, reference) for V in speeds)]


def table5(speeds=PAPER_SPEEDS, weighting=1, airfoil=None, reference=False):
    """Table 5: uncontrolled and LQR poles over speeds."""
    p = _airfoil(airfoil)
    return [{k: v for k, v in _lqr_row(V, weighting, p, reference).items() if k not in ("f", "g")}
            for V in speeds]


def table7(reference=False):
    """Table 7: the four Bryson weightings (Eqs. 14-15) as Q and R diagonals."""
    return [{"case": c, "y_max": [None if math.isinf(x) else x for x in w.y_max],
             "Q_diag": w.Q.diagonal().tolist(), "R_diag": w.R.diagonal().tolist()}
            for c, w in LQR_CASES.items()]


def _prediction_row(A0, A1, order, eps, d_omega, reading):
    """One row of Tables 3, 6, 9, 11: the hybrid prediction, the grid's ranges, the exact margin.

    ``grid`` holds what a uniform grid of step ``d_omega`` (the paper's, inferred in
    :mod:`airfoil_delay.paper_grid`) can print for the grid-read columns; ``gap`` is
    the prediction's relative distance to the exact margin (positive: unsafe side).
    """
    r = critical_delay_hybrid(A0, A1, order=order, eps=eps, d_omega=d_omega, reading=reading)
    row = {"order": r.order, "tau_c": r.tau_c, "omega_c": r.omega_c, "criterion": r.criterion,
           "re_minus": r.re_minus, "re_plus": r.re_plus, "tau_exact": r.tau_exact,
           "omega_exact": r.omega_exact, "gap": r.gap}
    if r.on_frontier:
        ranges = grid_ranges(A0, A1, r, step_spread=STEP_SPREAD)
        row["grid"] = {k: list(v) for k, v in ranges.items()}
    return row


@functools.lru_cache(maxsize=512)
def _hybrid_row(V, weighting, params, order, eps, d_omega, reading, reference):
    """One LQR case of Tables 3 and 6: the hybrid prediction (or the exact margin)."""
    d = design_lqr(V, weighting, params)
    A0, A1 = d.A, -d.B @ d.G
    if reference:  # the true delay margin: an independent value of tau_c and omega_c
        tau_c, omega_c = delay_margin_exact(A0, A1)
        return {"tau_c": tau_c, "omega_c": omega_c}
    return _prediction_row(A0, A1, order, eps, d_omega, reading)


def table3(V=30.0, weighting=1, airfoil=None, orders=(3, 4, 5, 6), eps=1e-2,
           d_omega=PAPER_D_OMEGA["table3"], reading="paper", reference=False):
    """Table 3: the hybrid prediction for each Taylor order at one speed (Sec. 4.1)."""
    p = _airfoil(airfoil)
    return [{**_hybrid_row(float(V), weighting, p, int(k), eps, d_omega, reading, reference),
             "order": int(k)} for k in orders]


def table6(speeds=PAPER_SPEEDS, weighting=1, airfoil=None, eps=1e-2,
           d_omega=PAPER_D_OMEGA["table6"], reading="paper", reference=False):
    """Table 6: lowest order of 3..6 meeting eps, and its prediction, over speeds (Sec. 4.2)."""
    p = _airfoil(airfoil)
    rows = []
    for V in progress(list(speeds), "Table 6"):
        row = _hybrid_row(float(V), weighting, p, None, eps, d_omega, reading, reference)
        rows.append({"V": float(V), **row})
    return rows


def table6_quotes(speeds=PAPER_SPEEDS, weighting=1, airfoil=None, eps=1e-2,
                  d_omega=PAPER_D_OMEGA["table6"], reading="paper", reference=False):
    """The numbers Sec. 4.2 quotes from Table 6 (smallest tau_c, omega_c at both ends)."""
    rows = {r["V"]: r for r in table6(speeds, weighting, airfoil, eps, d_omega, reading, reference)}
    lo, hi = min(rows), max(rows)
    return [{"quantity": "tau_c_V60", "value": rows[hi]["tau_c"]},
            {"quantity": "omega_c_V25", "value": rows[lo]["omega_c"]},
            {"quantity": "omega_c_V60", "value": rows[hi]["omega_c"]}]


def fig4(V=30.0, weighting=1, airfoil=None, chi=0.01, t_end=2.0, order=6, reference=False):
    """The frequency Sec. 4.1 measures on Fig. 4 (LQR, response at tau_c (1 + chi))."""
    A0, A1 = lqr_delay_system(V, weighting, _airfoil(airfoil))
    data = response_data(A0, A1, chi=chi, t_end=t_end, order=order)
    value = data.root_above.imag if reference else data.measured_above.omega
    return [{"quantity": "fig4_omega", "value": float(value)}]


def fig11(V=30.0, airfoil=None, chi=0.01, t_end=2.0, order=6, reference=False):
    """The frequencies Sec. 4.3 measures on Fig. 11, from the gains printed in Table 8.

    Table 8's gains are the paper's *input data* here (its own pole placement is
    not reproduced yet, issue 5); what is computed is the response to them.
    """
    rows = []
    for r in load_table("table8")["rows"]:
        A0, A1 = placement_delay_system(V, r["f"], r["g"], _airfoil(airfoil))
        data = response_data(A0, A1, chi=chi, t_end=t_end, order=order)
        value = data.root_above.imag if reference else data.measured_above.omega
        name = "fig11_omega_30plus" if r["case"] == "30+" else "fig11_omega_30minus"
        rows.append({"quantity": name, "value": float(value)})
    return rows


#: Random starts and seed of the placement families (Tables 8-11, Fig. 9).
N_STARTS, SEED = 40, 0


@functools.lru_cache(maxsize=64)
def _families(V, gamma, params, n_starts, seed):
    A, B = state_space(V, params)
    return placement_families(A, B, paper_poles(A, gamma), n_starts=n_starts, seed=seed)


#: 5-sweep placements per speed (MATLAB's ``place``) whose spread bounds each family; the
#: ranges stop growing by about 1000 (measured at V = 27 m/s: the same at 1000 and 2000).
N_MEMBERS = 1000


def family_members(V, gamma=-1.0, params=None, n=N_MEMBERS, seed=SEED):
    """``n`` KNV method-0 placements (5 sweeps, as MATLAB's ``place``) from random
    rotations of the SVD bases at speed ``V``, and the family of each (+1: V+, -1: V-).

    A member belongs to the family whose converged representative it correlates with
    best (r_ab, Eq. 28), as Fig. 8 groups the gains; on 1500 members at 25-35 m/s this
    agrees everywhere with the sign of Delta omega_c, the definition of Sec. 4.3.1.

    Returns
    -------
    gains : (n, 2, 4) ndarray
    family : (n,) ndarray of +1 / -1
    """
    p = _airfoil(params)
    A, B = state_space(V, p)
    poles = paper_poles(A, gamma)
    F = _families(float(V), gamma, p, N_STARTS, SEED)
    rng = np.random.default_rng(seed)
    gains = np.array([place_knv0(A, B, poles, 5, rotate=rng).G for _ in range(int(n))])
    r = correlation_matrix(np.concatenate([[F.plus.G, F.minus.G], gains]))[2:, :2]
    return gains, np.where(r[:, 0] > r[:, 1], 1, -1)


@functools.lru_cache(maxsize=64)
def _family_spread(V, gamma, params, n, seed):
    """``{sign: {entry: [low, high]}}``: the range of each entry of f and g over the
    members of each family (:func:`family_members`): what MATLAB's ``place`` can print
    for a gain of that family, its SVD bases being arbitrary (Sec. 4.3)."""
    gains, family = family_members(V, gamma, params, n, seed)
    spread = {}
    for sign, k in (("+", 1), ("-", -1)):
        members = gains[family == k]
        if not members.size:
            continue
        (f_lo, g_lo), (f_hi, g_hi) = split_gain(members.min(axis=0)), split_gain(members.max(axis=0))
        spread[sign] = {f"{name}[{i},{j}]": [float(lo[i, j]), float(hi[i, j])]
                        for name, lo, hi in (("f", f_lo, f_hi), ("g", g_lo, g_hi))
                        for i in range(2) for j in range(2)}
    return spread


def _placement_rows(speeds, gamma, params, n_starts, seed, spread=False):
    """One converged gain per family and speed; with ``spread``, the family's range of
    5-sweep gains beside it (for the comparison with Tables 8 and 10)."""
    rows = []
    for V in speeds:
        F = _families(float(V), gamma, params, n_starts, seed)
        ranges = _family_spread(float(V), gamma, params, N_MEMBERS, seed) if spread else {}
        for sign, P in (("-", F.minus), ("+", F.plus)):
            f, g = split_gain(P.G)
            rows.append({"case": f"{int(V)}{sign}", "V": float(V), "f": f.tolist(), "g": g.tolist(),
                         **({"family": ranges.get(sign)} if spread else {})})
    return rows


def own_placement_rows(speeds, gamma=-1.0, params=None):
    """``[{case, V, f, g}, ...]``: this companion's gain of each family at each speed."""
    return _placement_rows(speeds, gamma, _airfoil(params), N_STARTS, SEED)


def table8(V=30.0, gamma=-1.0, airfoil=None, n_starts=N_STARTS, seed=SEED, reference=False):
    """Table 8: one pole-placement gain per family at one speed (Sec. 4.3, Eq. 16).

    The gains are converged KNV method-0 solutions from random starts (see
    :func:`airfoil_delay.placement.placement_families`); the paper's printed gains
    are MATLAB's 5-sweep iterates from its own SVD bases, members of the same two
    families but not the same numbers. Each row carries ``family``, the range of
    every entry over the family's 5-sweep members, which the regression compares the
    printed entries with.
    """
    rows = _placement_rows([V], gamma, _airfoil(airfoil), n_starts, seed, spread=True)
    return [{k: r[k] for k in ("case", "f", "g", "family")} for r in rows[::-1]]  # 30+ first


def table10(speeds=tuple(range(25, 36)), gamma=-1.0, airfoil=None, n_starts=N_STARTS, seed=SEED,
            reference=False):
    """Table 10: the two families' gains from V = 25 to 35 m/s (with their families' ranges)."""
    return _placement_rows(speeds, gamma, _airfoil(airfoil), n_starts, seed, spread=True)


def _gains(table, source, speeds, gamma, params, n_starts, seed):
    """``{case: (V, G)}`` from the paper's printed gains (input data) or our own."""
    if source == "published":
        rows = load_table(table)["rows"]
    elif source == "own":
        rows = _placement_rows(speeds, gamma, params, n_starts, seed)
    else:
        raise ValueError(f"gains must be 'published' or 'own', got {source!r}")
    return {r["case"]: (float(r.get("V", int(r["case"][:-1]))), join_gain(r["f"], r["g"]))
            for r in rows}


def placement_gains(table, gains, V, gamma=-1.0, params=None, n_starts=N_STARTS, seed=SEED):
    """``{case: G}`` at speed ``V``: Table 8's or 10's printed gains (``gains="published"``,
    input data) or this companion's (``"own"``)."""
    cases = _gains(table, gains, [V], gamma, _airfoil(params), n_starts, seed)
    return {c: G for c, (Vc, G) in cases.items() if Vc == float(V)}


def _hybrid_case(V, G, params, order, eps, d_omega, reading, reference):
    A, B = state_space(V, params)
    A0, A1 = A, -B @ G
    if reference:
        tau_c, omega_c = delay_margin_exact(A0, A1)
        return {"tau_c": tau_c, "omega_c": omega_c}
    row = _prediction_row(A0, A1, order, eps, d_omega, reading)
    del row["order"]
    return row


def table9(V=30.0, orders=(3, 4, 5, 6), gains="published", gamma=-1.0, airfoil=None,
           n_starts=N_STARTS, seed=SEED, eps=1e-2, d_omega=PAPER_D_OMEGA["table9"],
           reading="paper", reference=False):
    """Table 9: the hybrid prediction by order for cases 30+ and 30-.

    ``gains="published"`` takes Table 8's printed gains as input data (the
    regression of Table 9); ``"own"`` this companion's placement.
    """
    p = _airfoil(airfoil)
    cases = _gains("table8", gains, [V], gamma, p, n_starts, seed)
    return [{"case": c, "order": int(k),
             **_hybrid_case(Vc, G, p, int(k), eps, d_omega, reading, reference)}
            for c in sorted(cases, key=lambda c: c[-1] == "-") for k in orders
            for Vc, G in [cases[c]]]


def table11(speeds=tuple(range(25, 36)), order=5, gains="published", gamma=-1.0, airfoil=None,
            n_starts=N_STARTS, seed=SEED, eps=1e-2, d_omega=PAPER_D_OMEGA["table11"],
            reading="paper", reference=False):
    """Table 11: the order-5 prediction for both families from V = 25 to 35 m/s."""
    p = _airfoil(airfoil)
    cases = _gains("table10", gains, speeds, gamma, p, n_starts, seed)
    return [{"case": c, "V": Vc, **_hybrid_case(Vc, G, p, order, eps, d_omega, reading, reference)}
            for c, (Vc, G) in cases.items()]


def fig7(V=30.0, gamma=-1.0, airfoil=None, n=100, eps_max=1e-8, seed=0, reference=False):
    """The numbers Sec. 4.3 quotes with Fig. 7: omega_0, the two groups' critical delays
    and the signs of their Delta omega_c, and the signs that define cases 30+ and 30-.

    A group's value is the median exact critical delay of its members (bases rotated);
    its sign that of the median Delta omega_c. The signs of 30+ and 30- are those of
    the exact margins of the gains printed in Table 8 (input data).
    """
    p = _airfoil(airfoil)
    d = perturbation_data(V, gamma, n, eps_max, seed=seed, params=p)
    g = d.groups("rotated")
    tau, dw = d.tau_c["rotated"], d.delta_omega("rotated")
    low, high = (g < 0, g > 0) if np.median(tau[g < 0]) < np.median(tau[g > 0]) else (g > 0, g < 0)
    rows = [{"quantity": "omega_0_V30", "value": d.omega_0},
            {"quantity": "fig7_tau_c_group_minus", "value": float(np.median(tau[g < 0]))},
            {"quantity": "fig7_tau_c_group_plus", "value": float(np.median(tau[g > 0]))},
            {"quantity": "fig7_sign_delta_omega_group_0075", "value": float(np.sign(np.median(dw[low])))},
            {"quantity": "fig7_sign_delta_omega_group_0175", "value": float(np.sign(np.median(dw[high])))}]
    A, B = state_space(V, p)
    for r in load_table("table8")["rows"]:
        _, omega_c = delay_margin_exact(A, -B @ join_gain(r["f"], r["g"]))
        name = "sign_delta_omega_30plus" if r["case"] == "30+" else "sign_delta_omega_30minus"
        rows.append({"quantity": name, "value": float(np.sign(omega_c - d.omega_0))})
    return rows


def fig9(V=30.0, gamma=-1.0, airfoil=None, order=6, reference=False):
    """The delay at which modes I and II of case 30- cross in frequency (Sec. 4.3, Fig. 9)."""
    p = _airfoil(airfoil)
    F = _families(float(V), gamma, p, N_STARTS, SEED)
    A, B = state_space(V, p)
    d = fig5_data(A, -B @ F.minus.G, order=order, tau_max=0.01, n_tau=1001)
    branches = d.exact if reference else d.taylor
    gap = branches[:, 0].imag - branches[:, 1].imag
    k = int(np.nonzero(np.sign(gap[1:]) != np.sign(gap[:-1]))[0][0])
    tau = d.taus[k] - gap[k] * (d.taus[k + 1] - d.taus[k]) / (gap[k + 1] - gap[k])
    return [{"quantity": "fig9_tau_mode_crossing_30minus", "value": float(tau)}]


def fig2(airfoil=None, reference=False):
    """The numbers Sec. 2 quotes from Fig. 2: V = 0 modes, flutter and frequency crossing."""
    p = _airfoil(airfoil)
    lam0 = ref.eigenvalues_quartic(0.0, p) if reference else eigenvalues(0.0, p)
    lam0 = lam0[lam0.imag > 0]
    lam0 = lam0[np.argsort(lam0.imag)]  # mode I: the lower frequency
    V_f, omega_f = flutter_speed(p)
    V_x, omega_x = frequency_crossing(p)
    if reference:  # refine on the quartic: Re = 0 for flutter, equal frequencies for the crossing
        V_f, omega_f = _reference_flutter(p, V_f)
        V_x, omega_x = _reference_crossing(p, V_x)
    values = {"omega_I0": lam0[0].imag, "omega_II0": lam0[1].imag, "re_I0": lam0[0].real,
              "re_II0": lam0[1].real, "V_f": V_f, "omega_f": omega_f, "V_cross": V_x,
              "omega_cross": omega_x}
    return [{"quantity": k, "value": float(v)} for k, v in values.items()]


def _reference_flutter(p, guess):
    def abscissa(v):
        r = ref.eigenvalues_quartic(v, p)
        return r[r.imag > 0].real.max()

    V = brentq(abscissa, guess - 0.5, guess + 0.5, xtol=1e-13)
    r = ref.eigenvalues_quartic(V, p)
    r = r[r.imag > 0]
    return V, r[np.argmax(r.real)].imag


def _reference_crossing(p, guess):
    def gap(v):  # above V_f the unstable mode I is the one of larger real part
        r = ref.eigenvalues_quartic(v, p)
        r = r[r.imag > 0]
        r = r[np.argsort(-r.real)]
        return r[0].imag - r[1].imag

    V = brentq(gap, guess - 0.5, guess + 0.5, xtol=1e-13)
    r = ref.eigenvalues_quartic(V, p)
    return V, r[r.imag > 0].imag.mean()


#: Result id -> (published table it is compared with, function, quantities of "text").
RESULTS = {
    "table1": ("table1", table1),
    "fig2": ("text", fig2),
    "table2": ("table2", table2),
    "table4": ("table4", table4),
    "table5": ("table5", table5),
    "table7": ("table7", table7),
    "table3": ("table3", table3),
    "table6": ("table6", table6),
    "table6_quotes": ("text", table6_quotes),
    "fig4": ("text", fig4),
    "fig11": ("text", fig11),
    "fig7": ("text", fig7),
    "fig9": ("text", fig9),
    "table8": ("table8", table8),
    "table9": ("table9", table9),
    "table10": ("table10", table10),
    "table11": ("table11", table11),
}

#: Results whose ``reference=True`` rows hold the same quantities, by other methods
#: (for Tables 3 and 6 they hold the true delay margin instead of the prediction; for
#: Figs. 4 and 11 the rightmost root's frequency instead of the measured one).
SAME_QUANTITY_REFERENCE = ("table1", "fig2", "table2", "table4", "table5", "table7")

#: Results not reproduced yet, and the issue that will.
ISSUE_OF = {}


def _round_sig(x, sig=10):
    """Round floats for stable JSON (platform BLAS differences stay below 1e-10)."""
    if isinstance(x, float):
        return None if not math.isfinite(x) else float(f"{x:.{sig}g}")
    if isinstance(x, list):
        return [_round_sig(v, sig) for v in x]
    if isinstance(x, dict):
        return {k: _round_sig(v, sig) for k, v in x.items()}
    return x


@dataclasses.dataclass
class Result:
    """Computed rows of one result, with what is needed to compare and save them.

    Attributes
    ----------
    id : str
        ``"table2"``, ``"fig2"``, ...
    table : str
        The published table compared with (``"text"`` for quoted numbers).
    rows : list of dict
        Rows shaped like the published ones.
    setting : dict
        The parameters used.
    paper_setting : bool
        Whether they are the paper's (only then is the comparison meaningful).
    """

    id: str
    table: str
    rows: list
    setting: dict
    paper_setting: bool
    defaults: dict = None

    def meta(self):
        return load_table(self.table)

    def checks(self):
        """Comparison with the published numbers (see :mod:`airfoil_delay.regression`)."""
        if not self.paper_setting:
            raise ValueError("the comparison with the paper needs the paper's setting; "
                             f"this run used {self.setting}")
        checks = compare_rows(self.table, self.rows)
        if self.table == "text":  # only the quotes that belong to this result
            mine = {f"{r['quantity']} | value" for r in self.meta()["rows"]
                    if r["result"] == self.id.removesuffix("_quotes")}
            checks = [c for c in checks if c.key in mine]
        return checks

    def comparison(self, show="differences"):
        """Text summary of :meth:`checks`: counts by class, then the numbers not matched
        at printed precision."""
        if not self.paper_setting:
            return f"Setting {self.setting} differs from the paper's: no published numbers to compare."
        return format_checks(self.checks(), show=show)

    def render(self, compare=None, columns=None):
        """The rows in the paper's layout and precision; published rows beside them
        in the paper's setting (see :func:`airfoil_delay.tables.render`)."""
        compare = self.paper_setting if compare is None else compare
        rows = self.rows
        if self.table == "text":  # quoted numbers: one line each
            columns = columns or ["value"]
            pub = {r["quantity"]: r for r in self.meta()["rows"]}
            rows = [{**r, "decimals": pub[r["quantity"]]["decimals"]} for r in rows]
        return render(self.table, rows, compare=compare and self.paper_setting, columns=columns)

    def versus_exact(self, columns=("tau_c", "omega_c")):
        """The rows beside the independent reference (for Tables 3 and 6, the exact
        delay margin), with the difference per row."""
        ref = reproduce(self.id, reference=True, **self.setting)
        return render_versus(self.table, self.rows, ref.rows, columns,
                             names=("hybrid", "exact") if self.id not in SAME_QUANTITY_REFERENCE
                             else ("library", "reference"))

    def gain_agreement(self):
        """For Tables 8 and 10: per case, r_ab (Eq. 28) between the printed and the computed
        gain and the exact critical delay of each, as text (the gains themselves differ:
        the placement is not unique)."""
        if self.table not in ("table8", "table10") or not self.paper_setting:
            raise ValueError("gain_agreement compares Tables 8 and 10 in the paper's setting")
        own = {r["case"]: join_gain(r["f"], r["g"]) for r in self.rows}
        lines = []
        for r in self.published():
            A, B = state_space(float(r["case"][:-1]), _airfoil(self.setting.get("airfoil")))
            rab, t_p, t_c = family_agreement(A, B, join_gain(r["f"], r["g"]), own[r["case"]])
            lines.append(f"{r['case']:>4}: r_ab(printed, computed) = {rab:.5f}; exact tau_c "
                         f"printed gain {t_p:.4f} s, computed gain {t_c:.4f} s")
        return "\n".join(lines)

    def published(self):
        """The published rows this result is compared with (quotes: ``{quantity: value}``)."""
        rows = self.meta()["rows"]
        if self.table == "text":
            return {r["quantity"]: r["value"] for r in rows
                    if r["result"] == self.id.removesuffix("_quotes")}
        return rows

    def save(self):
        """Write ``<id>.json`` in data/computed (paper setting) or build/custom/; return its path."""
        folder = output_dir("computed", self.paper_setting, {"id": self.id, **self.setting})
        path = folder / f"{self.id}.json"
        # The paper's setting is saved in one form (30 and 30.0, {} and {"m": 2.049} alike),
        # so that every run of it writes the same bytes.
        setting = self.defaults if self.paper_setting and self.defaults is not None else self.setting
        body = {"id": self.id, "table": self.table, "setting": _round_sig(setting),
                "paper_setting": self.paper_setting, "rows": _round_sig(self.rows)}
        write_atomic(path, json.dumps(body, indent=1) + "\n")
        return relative(path)


def _defaults(func):
    return {k: v.default for k, v in inspect.signature(func).parameters.items()
            if k != "reference"}


def reproduce(result_id, reference=False, **setting):
    """Compute one result; parameters not given take the paper's values.

    Parameters
    ----------
    result_id : str
        A key of :data:`RESULTS`.
    reference : bool, optional
        Use the independent methods of :mod:`airfoil_delay.reference`.
    **setting
        Parameters of the result's function (e.g. ``V``, ``weighting``,
        ``airfoil`` as a dict of Table 1 fields to change).

    Returns
    -------
    Result

    Examples
    --------
    >>> r = reproduce("table2")
    >>> r.paper_setting, r.rows[0]["f"][0]
    (True, [16.910..., 7.943...])
    """
    if result_id not in RESULTS:
        pending = f" (issue {ISSUE_OF[result_id]})" if result_id in ISSUE_OF else ""
        raise ValueError(f"result {result_id!r} is not reproduced yet{pending}; "
                         f"available: {', '.join(RESULTS)}")
    table, func = RESULTS[result_id]
    defaults = _defaults(func)
    unknown = set(setting) - set(defaults)
    if unknown:
        raise ValueError(f"{result_id} takes {sorted(defaults)}, not {sorted(unknown)}")
    full = {**defaults, **setting}
    for k, v in full.items():
        if isinstance(v, range):
            full[k] = list(v)
    paper = all(_same(full[k], defaults[k]) for k in defaults)
    rows = func(reference=reference, **full)
    canonical = {k: list(v) if isinstance(v, (range, tuple)) else v for k, v in defaults.items()}
    return Result(result_id, table, rows, full, paper, canonical)


def _same(a, b):
    """Whether two parameter values are the same setting (airfoils compared resolved)."""
    def norm(x):
        if x is None or isinstance(x, (dict, AirfoilParameters)):
            return _airfoil(x)
        return list(x) if isinstance(x, (range, tuple, list)) else x
    return norm(a) == norm(b)


@dataclasses.dataclass(frozen=True)
class Fig12Data:
    """Fig. 12: (tau_c, omega_c) of both placement families over V, and their correlation.

    ``families[sign]`` is ``(tau_c, omega_c)`` arrays over ``speeds`` (order-5 hybrid
    prediction); ``R`` the correlation r_ab (Eq. 28) of all gains, V- first then V+,
    with ``labels`` naming them.
    """

    speeds: list
    families: dict
    R: np.ndarray
    labels: list


def fig12_data(speeds=tuple(range(25, 36)), gamma=-1.0, params=None, order=5):
    """Data of Fig. 12 for this companion's own placements."""
    rows = table11(speeds, order=order, gains="own", gamma=gamma, airfoil=params)
    gains = own_placement_rows(speeds, gamma, params)
    families = {s: (np.array([r["tau_c"] for r in rows if r["case"].endswith(s)]),
                    np.array([r["omega_c"] for r in rows if r["case"].endswith(s)]))
                for s in "+-"}
    ordered = ([r for r in gains if r["case"].endswith("-")]
               + [r for r in gains if r["case"].endswith("+")])
    R = correlation_matrix([join_gain(r["f"], r["g"]) for r in ordered])
    return Fig12Data(list(speeds), families, R, [r["case"] for r in ordered])
