"""Sec. 2 of the paper: the airfoil (Table 1) and its flutter without control (Fig. 2)."""
import numpy as np
from scipy.optimize import brentq

from .. import reference as ref
from ..model import eigenvalues, flutter_speed, frequency_crossing, mode_branches
from . import figures
from .items import Item, Rows
from .results import params_of

__all__ = ["ITEMS", "table1", "fig2"]


def table1(airfoil=None):
    """Table 1: the airfoil parameters in use (with the derived x_alpha, I_alpha)."""
    p = params_of(airfoil)
    return [{k: v for k, v in p.as_dict().items()}]


def fig2(airfoil=None, reference=False):
    """The numbers Sec. 2 quotes from Fig. 2: V = 0 modes, flutter and frequency crossing."""
    p = params_of(airfoil)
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




def _fig2_figure(run):
    result = run.result("fig2")
    computed = {r["quantity"]: r["value"] for r in result.rows}
    v = run.values
    branches = mode_branches(np.arange(0.0, v["V_max"] + v["dV"] / 2, v["dV"]), params_of(v["airfoil"]))
    return figures.fig2(branches, computed["V_f"], computed["omega_f"],
                        published=result.published() if result.paper_setting else None)


ITEMS = [
    Item("fig2", 1, "Fig. 2 — Stability of the uncontrolled airfoil", "figure", "2",
         "01_fig02_uncontrolled_stability.ipynb",
         setting={"V_max": 60.0, "dV": 0.5, "airfoil": {}},
         results={"table1": Rows("table1", table1),
                  "fig2": Rows("text", fig2, quote_group="fig2", same_quantity_reference=True)},
         figures={"fig02": _fig2_figure}),
]
