"""Could the paper's LQR digits come from unrounded inputs? A linear programme on Table 1.

Table 1 prints each parameter to a few digits; the paper may have computed with
more. If the last-digit differences of Tables 4 and 5 came from that rounding, some
choice of the inputs, each within half a unit of its last printed digit, would
reproduce every printed digit. :func:`fit_inputs` looks for the choice that
minimises the worst residual, in units of each number's last printed digit (a
Chebyshev fit): it linearises the printed numbers in the inputs (central
differences), solves the linear programme with HiGHS (``scipy.optimize.linprog``)
and recomputes the numbers at the optimum without linearisation. A worst residual
at or below 0.5 means that such a rounding exists.

The span ``s_p = 1 m`` is the unit of the per-span model and is kept exact. Numbers
listed as misprints (off by more than two units of the last digit) are left out
of the fit, since no rounding of the inputs can produce them.
"""
import dataclasses

import numpy as np
from scipy.optimize import linprog

from ..parameters import AirfoilParameters
from .published import flatten, load_table, published_numbers
from .section4_2 import table4, table5

__all__ = ["HALF_UNITS", "EXCLUDED", "InputFit", "fit_inputs", "printed_numbers", "computed_numbers"]

#: Half a unit of the last digit Table 1 prints, per free input.
HALF_UNITS = {"m": 0.0005, "a_bar": 0.00005, "b": 0.0005, "k_alpha": 0.0005, "k_h": 0.05,
              "c_alpha": 0.0005, "c_h": 0.005, "rho_a": 0.0005, "I_cg": 0.00005, "x_cg": 0.00005}

#: Printed numbers left out: misprints several units off (see data/errata.json).
EXCLUDED = {("table4", "V=45 | g[0,1]"), ("table5", "V=32 | lambda12_uncontrolled.re"),
            ("table5", "V=52 | lambda12_controlled.re")}

_TABLES = ("table4", "table5")


def printed_numbers(tables=_TABLES):
    """``{(table, key): (value, decimals)}`` of the printed numbers fitted."""
    out = {}
    for t in tables:
        for k, n in published_numbers(t).items():
            if (t, k) not in EXCLUDED:
                out[(t, k)] = (n.value, n.decimals)
    return out


def computed_numbers(params, keys):
    """The numbers ``keys`` computed for the airfoil ``params`` (LQR case 1)."""
    rows = {"table4": table4(airfoil=params), "table5": table5(airfoil=params)}
    flat = {t: flatten(load_table(t), rows[t]) for t in {t for t, _ in keys}}
    return np.array([flat[t][k][0] for t, k in keys])


@dataclasses.dataclass(frozen=True)
class InputFit:
    """Result of :func:`fit_inputs`.

    Attributes
    ----------
    keys : list of (table, key)
    delta : dict
        The change of each input at the optimum (within its half unit).
    worst_linear : float
        The optimum of the linear programme, in units of the last digit.
    worst : float
        The worst residual recomputed at the optimum (no linearisation).
    worst_key : (table, key)
        Where it occurs.
    residuals : ndarray
        Every residual at the optimum, units of the last digit (signed).
    nominal : ndarray
        The residuals with Table 1 as printed.
    """

    keys: list
    delta: dict
    worst_linear: float
    worst: float
    worst_key: tuple
    residuals: np.ndarray
    nominal: np.ndarray

    def summary(self):
        """Lines: nominal and optimal worst residuals, how many numbers stay beyond 0.5."""
        beyond = np.abs(self.residuals) > 0.5
        shifts = ", ".join(f"{k} {v / HALF_UNITS[k]:+.2f}" for k, v in self.delta.items())
        return "\n".join([
            f"{len(self.keys)} printed numbers of Tables 4 and 5 fitted (3 misprints left out)",
            f"Table 1 as printed: worst residual {np.abs(self.nominal).max():.2f} units of the last "
            f"digit, {int(np.sum(np.abs(self.nominal) > 0.5))} numbers beyond 0.5",
            f"best rounding of the inputs: worst residual {self.worst:.2f} units (linear programme "
            f"{self.worst_linear:.2f}) at {self.worst_key[0]} {self.worst_key[1]}, "
            f"{int(beyond.sum())} numbers beyond 0.5",
            f"inputs at the optimum, in half units of their last digit: {shifts}",
            "a rounding of Table 1 reproducing every printed digit "
            + ("exists" if self.worst <= 0.5 else "does not exist"),
        ])


def fit_inputs(rel_step=0.1):
    """The rounding of Table 1's inputs that best reproduces Tables 4 and 5 (see module).

    Parameters
    ----------
    rel_step : float, optional
        Central-difference step, as a fraction of each input's half unit.

    Returns
    -------
    InputFit
    """
    printed = printed_numbers()
    keys = list(printed)
    value = np.array([printed[k][0] for k in keys])
    unit = np.array([10.0 ** -printed[k][1] for k in keys])
    p0 = AirfoilParameters()
    names = list(HALF_UNITS)
    f0 = computed_numbers(p0, keys)
    J = np.empty((len(keys), len(names)))
    for j, name in enumerate(names):
        h = rel_step * HALF_UNITS[name]
        up = computed_numbers(p0.replace(**{name: getattr(p0, name) + h}), keys)
        down = computed_numbers(p0.replace(**{name: getattr(p0, name) - h}), keys)
        J[:, j] = (up - down) / (2 * h)
    # Variables: x = delta / half-unit (in [-1, 1]) and t; minimise t subject to
    # |(f0 - value + J diag(half) x) / unit| <= t.
    A = J * np.array([HALF_UNITS[n] for n in names]) / unit[:, None]
    r0 = (f0 - value) / unit
    ones = np.ones((len(keys), 1))
    res = linprog(np.r_[np.zeros(len(names)), 1.0],
                  A_ub=np.block([[A, -ones], [-A, -ones]]), b_ub=np.r_[-r0, r0],
                  bounds=[(-1, 1)] * len(names) + [(0, None)], method="highs")
    if not res.success:
        raise RuntimeError(f"the linear programme failed: {res.message}")
    delta = {n: float(x * HALF_UNITS[n]) for n, x in zip(names, res.x[:-1])}
    best = p0.replace(**{n: getattr(p0, n) + d for n, d in delta.items()})
    resid = (computed_numbers(best, keys) - value) / unit
    k = int(np.argmax(np.abs(resid)))
    return InputFit(keys, delta, float(res.x[-1]), float(abs(resid[k])), keys[k], resid, r0)
