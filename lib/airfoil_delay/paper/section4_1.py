"""Sec. 4.1 of the paper: the LQR controller at V = 30 m/s and its critical delay
(Tables 2 and 3, Figs. 3-5)."""
import functools

import numpy as np

from .. import reference as ref
from ..delay import delay_margin_exact
from ..lqr import LQRWeighting, design_lqr
from ..taylor import taylor_critical_delay
from ..tracking import match_to
from . import figures, studies
from .grid import PAPER_D_OMEGA
from .items import Item, Rows
from .published import load_table
from .results import pair, params_of, prediction_row

__all__ = ["ITEMS", "lqr_row", "hybrid_row", "table2", "table3", "fig4"]


def lqr_row(V, weighting, params, reference):
    d = design_lqr(V, weighting, params)
    f, g = d.f, d.g
    lam_u, lam_c = d.lambda_uncontrolled, d.lambda_controlled
    if reference:
        G = ref.lqr_gain_hamiltonian(d.A, d.B, d.Q, d.R)
        f, g = G[:, 2:].T, G[:, :2].T
        up = lambda z: z[z.imag > 0]  # noqa: E731 - the labels come from the library
        known = np.isfinite(lam_u)  # a mode that is not oscillatory has no label to match
        lam_u, lam_c = lam_u.copy(), lam_c.copy()
        lam_u[known] = match_to(lam_u[known], up(ref.eigenvalues_quartic(V, params)))
        lam_c[known] = match_to(lam_c[known], up(ref.closed_loop_quartic(V, f, g, params)))
    return {"V": float(V), "lambda12_uncontrolled": pair(lam_u[0]), "lambda34_uncontrolled": pair(lam_u[1]),
            "lambda12_controlled": pair(lam_c[0]), "lambda34_controlled": pair(lam_c[1]),
            "f": f.tolist(), "g": g.tolist()}


def table2(V=30.0, weighting=1, airfoil=None, reference=False):
    """Table 2: uncontrolled and LQR poles, f and g at one speed (Eqs. 12-15)."""
    return [lqr_row(V, weighting, params_of(airfoil), reference)]


@functools.lru_cache(maxsize=512)
def hybrid_row(V, weighting, params, order, eps, d_omega, reading, reference, lattice=None):
    """One LQR case of Tables 3 and 6: the hybrid prediction (or the exact margin), read on
    ``lattice`` too when given."""
    A0, A1 = design_lqr(V, weighting, params).system
    if reference:  # the true delay margin: an independent value of tau_c and omega_c
        tau_c, omega_c = delay_margin_exact(A0, A1)
        return {"tau_c": tau_c, "omega_c": omega_c}
    return prediction_row(A0, A1, order, eps, d_omega, reading, lattice)


def table3(V=30.0, weighting=1, airfoil=None, orders=(3, 4, 5, 6), eps=1e-2,
           d_omega=PAPER_D_OMEGA["table3"], reading="paper", reference=False):
    """Table 3: the hybrid prediction for each Taylor order at one speed (Sec. 4.1)."""
    p = params_of(airfoil)
    w = LQRWeighting.of(weighting)  # hashable, for the cache
    return [{**hybrid_row(float(V), w, p, int(k), eps, d_omega, reading, reference),
             "order": int(k)} for k in orders]


def fig4(V=30.0, weighting=1, airfoil=None, chi=0.01, t_end=2.0, order=6, reference=False):
    """The frequency Sec. 4.1 measures on Fig. 4 (LQR, response at tau_c (1 + chi))."""
    A0, A1 = design_lqr(V, weighting, params_of(airfoil)).system
    data = studies.response_data(A0, A1, chi=chi, t_end=t_end, order=order)
    value = data.root_above.imag if reference else data.measured_above.omega
    return [{"quantity": "fig4_omega", "value": float(value)}]




def _system(run):
    v = run.values
    return design_lqr(v["V"], v["weighting"], params_of(v["airfoil"])).system


def _fig3_data(V, weighting, orders, tau_max, omega_max, d_omega, airfoil):
    A0, A1 = design_lqr(V, weighting, params_of(airfoil)).system
    return studies.fig3_data(A0, A1, orders=tuple(orders), tau_max=tau_max, omega_max=omega_max,
                             d_omega=d_omega)


def prediction_lines(data):
    """One line per drawn order (tau_c, omega_c, criterion, gap), then the exact margin."""
    lines = [f"order {p}: tau_c = {r.tau_c:.4f} s, omega_c = {r.omega_c:.2f} rad/s, criterion "
             f"{r.criterion:.5f}, {100 * r.gap:+.2f} % from the exact margin"
             + (" (above it: unsafe)" if r.above_exact else "")
             for p, r in data.predictions.items()]
    return "\n".join(lines + [f"exact:   tau_c = {data.tau_exact:.4f} s, omega_c = "
                              f"{data.omega_exact:.2f} rad/s"])


def _fig3_figure(run):
    orders = run.values["orders"]
    published = {r["order"]: (r["tau_c"], r["omega_c"]) for r in load_table("table3")["rows"]
                 if r["order"] in orders} if run.paper else None
    return figures.fig3(run.data, published=published,
                        title=f"LQR ({figures.weighting_label(run.values['weighting'])}) at V = {run.values['V']:g} m/s")


def _fig4_data(V, weighting, order, chi, t_end, airfoil):
    A0, A1 = design_lqr(V, weighting, params_of(airfoil)).system
    return studies.response_data(A0, A1, chi=chi, t_end=t_end, order=order)


def _fig4_summary(run):
    data, order = run.data, run.values["order"]
    lines = [f"tau_c = {data.tau_c:.4f} s (hybrid, order {order}); exact {data.tau_exact:.4f} s"]
    for name, m, r in (("tau_c (1 - chi)", data.measured_below, data.root_below),
                       ("tau_c (1 + chi)", data.measured_above, data.root_above)):
        lines.append(f"{name}: measured {m.sigma:+.3f} 1/s, {m.omega:.2f} rad/s; "
                     f"rightmost root {r.real:+.3f} 1/s, {r.imag:.2f} rad/s")
    return "\n".join(lines)


def _fig4_figure(run):
    quoted = {r["quantity"]: r["value"] for r in load_table("text")["rows"]}
    return figures.fig4(run.data, published=quoted["fig4_omega"] if run.paper else None,
                        suptitle=f"LQR ({figures.weighting_label(run.values['weighting'])}) at V = {run.values['V']:g} m/s")


def _fig5_data(V, weighting, order, tau_max, airfoil):
    A0, A1 = design_lqr(V, weighting, params_of(airfoil)).system
    return studies.fig5_data(A0, A1, order=order, tau_max=tau_max)


def _fig5_summary(run):
    data, v = run.data, run.values
    tau_p, lam_p = taylor_critical_delay(*_system(run), v["order"], v["tau_max"])
    return "\n".join([
        f"order {v['order']}: mode I crosses at tau = {tau_p:.4f} s, omega = {lam_p.imag:.2f} rad/s",
        f"exact:   tau_c = {data.tau_exact:.4f} s",
        f"mode II moves by at most {abs(data.taylor[:, 1] - data.taylor[0, 1]).max():.2f} 1/s"])


_AT_30 = {"V": 30.0, "weighting": 1}

ITEMS = [
    Item("table2", 2, "Table 2 — LQR controller at V = 30 m/s", "table", "4.1",
         "02_table02_lqr_v30.ipynb", setting={**_AT_30, "airfoil": {}},
         results={"table2": Rows("table2", table2, same_quantity_reference=True)}),
    Item("table3", 3, "Table 3 — Critical delay by Taylor order, LQR at V = 30 m/s", "table", "4.1",
         "03_table03_hybrid_orders_v30.ipynb",
         setting={**_AT_30, "orders": [3, 4, 5, 6], "eps": 0.01, "d_omega": PAPER_D_OMEGA["table3"],
                  "reading": "paper", "airfoil": {}},
         results={"table3": Rows("table3", table3)}),
    Item("fig3", 4, "Fig. 3 — Frontier τ(ω) and Taylor branches, LQR at V = 30 m/s", "figure", "4.1",
         "04_fig03_frontier_taylor_v30.ipynb",
         setting={**_AT_30, "orders": [3, 5, 6], "tau_max": 0.04, "omega_max": 100.0,
                  "d_omega": PAPER_D_OMEGA["table3"], "airfoil": {}},
         compute=_fig3_data, figures={"fig03": _fig3_figure},
         texts={"summary": lambda run: prediction_lines(run.data)}),
    Item("fig4", 5, "Fig. 4 — Time responses around the critical delay, LQR at V = 30 m/s", "figure",
         "4.1", "05_fig04_time_responses_lqr_v30.ipynb",
         setting={**_AT_30, "order": 6, "chi": 0.01, "t_end": 2.0, "airfoil": {}},
         compute=_fig4_data, results={"fig4": Rows("text", fig4, quote_group="fig4")},
         figures={"fig04": _fig4_figure}, texts={"summary": _fig4_summary}),
    Item("fig5", 6, "Fig. 5 — The two primary eigenvalues versus the delay, LQR at V = 30 m/s",
         "figure", "4.1", "06_fig05_primary_eigenvalues_v30.ipynb",
         setting={**_AT_30, "order": 6, "tau_max": 0.04, "airfoil": {}},
         compute=_fig5_data, figures={"fig05": lambda run: figures.fig5(
             run.data, title=f"LQR ({figures.weighting_label(run.values['weighting'])}) at V = {run.values['V']:g} m/s: "
                             rf"$\tau$ from 0 (open) to {run.values['tau_max']:g} s (filled)")},
         texts={"summary": _fig5_summary}),
]
