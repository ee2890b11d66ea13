"""The paper's hybrid predictor of the critical delay (Sec. 3.2.3, Eqs. 26-27).

Along the frontier ``(tau(omega), omega)`` of the frequency sweep
(:func:`airfoil_delay.delay.frontier`), the eigenvalues of the order-p Taylor
approximation are computed at ``tau(omega)``. The prediction is the point of the
frontier where a primary eigenvalue's real part changes sign from negative (at
the smaller delay tau_-) to positive (at the larger tau_+), Eq. (26), with the
quality criterion

    |Im(lambda_i(tau(omega))) - omega| / omega < eps,                     (Eq. 27)

and, with ``order=None``, the lowest order of 3..6 meeting it (as in Table 6).

What is reported follows the paper's tables: ``tau_c`` is the delay of that point
(which is where the order-p primary eigenvalue itself crosses, its own critical
delay) and ``omega_c`` the eigenvalue's imaginary part there (Table 3 prints
Im lambda, not the frontier's omega). The sign change is bracketed between two
samples of the frequency grid and refined by Brent's method; ``re_minus`` and
``re_plus`` are the real parts at the two bracketing samples, so they depend on
the grid step ``d_omega``, as the paper's do (its grid is not given). When the
frontier never reaches the order-p critical delay, Eq. (26) has no solution on
it: the prediction is then the order-p crossing alone, with ``criterion``,
``re_minus`` and ``re_plus`` undefined (nan) and ``on_frontier`` False.

Sinou and Chomette (2021), J. Sound Vib. 500, 116013; Sinou (2022), Sec. 3.2.3.
"""
import dataclasses
import math

import numpy as np
from scipy.optimize import brentq

from ._validation import finite_scalar
from .delay import _omega_range, delay_margin_exact, delay_system, frontier
from .taylor import _order, taylor_critical_delay, taylor_eigenvalues
from .tracking import match_to

__all__ = ["Candidate", "HybridPrediction", "critical_delay_hybrid", "PAPER_ORDERS"]

#: Orders tried, lowest first, when ``order=None`` (Table 6).
PAPER_ORDERS = (3, 4, 5, 6)


@dataclasses.dataclass(frozen=True)
class Candidate:
    """One sign change of Eq. (26) along the frontier, for one order.

    Attributes
    ----------
    tau_c : float
        The delay of the refined point of the frontier where ``Re lambda = 0``.
    omega_c : float
        ``Im lambda`` there: the predicted flutter frequency (as the paper prints it).
    omega_frontier : float
        The frontier's own frequency at that point (``tau(omega_frontier) = tau_c``).
    eigenvalue : complex
        The Taylor eigenvalue there (positive imaginary part).
    criterion : float
        Eq. (27) at that point: ``|omega_c - omega_frontier| / omega_frontier``.
    re_minus, re_plus : float
        Real parts at the bracketing grid samples of smaller and larger delay.
    primary : bool or None
        Whether the eigenvalue is primary (followed from tau = 0), when checked.
    """

    order: int
    tau_c: float
    omega_c: float
    omega_frontier: float
    eigenvalue: complex
    criterion: float
    re_minus: float
    re_plus: float
    primary: object = None


@dataclasses.dataclass(frozen=True)
class HybridPrediction:
    """Result of :func:`critical_delay_hybrid`.

    Attributes
    ----------
    tau_c, omega_c : float
        The predicted critical delay (s) and flutter frequency (rad/s).
    order : int
        The Taylor order p used.
    criterion, re_minus, re_plus : float
        Eqs. (27) and (26) for the prediction (nan when not ``on_frontier``).
    meets_eps : bool
        ``criterion < eps``.
    on_frontier : bool
        Whether the frontier reaches the order-p crossing (Eq. 26 has a solution).
    eps : float
    candidates : dict
        ``{order: [Candidate, ...]}``: every sign change found, per order tried.
    omega, tau : ndarrays
        The frontier sampled on the frequency grid.
    """

    tau_c: float
    omega_c: float
    order: int
    criterion: float
    re_minus: float
    re_plus: float
    meets_eps: bool
    on_frontier: bool
    eps: float
    candidates: dict
    omega: np.ndarray
    tau: np.ndarray


def _sign_changes(A0, A1, omega, tau, order, intervals=None):
    """Eigenvalue sign changes of Eq. (26) between adjacent samples of the frontier.

    Each eigenvalue of positive imaginary part at sample k is paired with its
    nearest neighbour at sample k + 1 (vectorised over all samples); pairs that
    move far (a jump of the frontier at a phase wrap-around) are skipped.
    ``intervals`` restricts the scan to the given k (pairs k, k + 1).
    Returns ``[(k, lambda_k, re_at_smaller_tau, re_at_larger_tau), ...]``.
    """
    ks = np.arange(omega.size - 1) if intervals is None else np.asarray(intervals, dtype=int)
    if ks.size == 0:
        return []
    a = taylor_eigenvalues(A0, A1, tau[ks], order)  # (K, nf), any order per row
    b = taylor_eigenvalues(A0, A1, tau[ks + 1], order)
    nearest = np.argmin(np.abs(a[:, :, None] - b[:, None, :]), axis=-1)
    b = np.take_along_axis(b, nearest, axis=-1)
    jump = np.abs(b - a) > 0.05 * np.maximum(np.abs(a), 1.0)
    forward = (tau[ks + 1] > tau[ks])[:, None]
    r_lo = np.where(forward, a.real, b.real)
    r_hi = np.where(forward, b.real, a.real)
    hit = (a.imag > 0) & ~jump & (r_lo < 0) & (r_hi > 0)
    return [(ks[i], a[i, j], r_lo[i, j], r_hi[i, j]) for i, j in zip(*np.nonzero(hit))]


def _refine(A0, A1, omega, k, lam_k, order, rank):
    """Brent's method on Re lambda(tau(omega)) between samples k and k+1."""
    def branch(w):
        t, _ = frontier(A0, A1, np.array([w]), rank)
        lam = taylor_eigenvalues(A0, A1, t, order)[0]
        return t[0], match_to(np.array([lam_k]), lam[lam.imag > 0])[0]

    w = brentq(lambda w: branch(w)[1].real, omega[k], omega[k + 1], xtol=1e-12)
    t, lam = branch(w)
    return w, t, lam


def critical_delay_hybrid(A0, A1, order=None, eps=1e-2, omega_min=None, omega_max=None,
                          d_omega=None, orders=PAPER_ORDERS, check_primary=True):
    """Predict the critical delay by the paper's hybrid method (Sec. 3.2.3).

    Parameters
    ----------
    A0, A1 : (n, n) array_like
        ``y' = A0 y + A1 y(t - tau)``; ``A0 + A1`` must be Hurwitz.
    order : int, optional
        Taylor order p >= 1. ``None``: the lowest of ``orders`` meeting ``eps``
        (the highest tried if none does, with ``meets_eps`` False).
    eps : float, optional
        Threshold of Eq. (27), > 0 (the paper's 1e-2).
    omega_min, omega_max : float, optional
        Frequency interval of the sweep, rad/s; by default around the exact
        crossing (``0.5 omega_exact`` to ``1.5 omega_exact``).
    d_omega : float, optional
        Grid step, rad/s (default: the interval / 400); it sets re_minus/re_plus.
    orders : sequence of int, optional
        Orders tried when ``order`` is None.
    check_primary : bool, optional
        Keep only sign changes of primary eigenvalues (followed from tau = 0);
        False also accepts a secondary eigenvalue crossing the frontier.

    Returns
    -------
    HybridPrediction

    Raises
    ------
    ValueError
        On bad matrices, an unstable delay-free system, order < 1, eps <= 0, a bad
        interval, a system stable for every delay, or when no primary eigenvalue of
        the orders tried crosses the imaginary axis.
    """
    A0, A1 = delay_system(A0, A1)
    eps = finite_scalar("eps", eps, low=0.0, low_open=True)
    tried = [_order(order)] if order is not None else [_order(p) for p in orders]
    if omega_min is None or omega_max is None:
        tau_x, omega_x = delay_margin_exact(A0, A1)
        if math.isinf(tau_x):
            raise ValueError("the system is stable for every delay: no critical delay to predict")
        omega_min = 0.5 * omega_x if omega_min is None else omega_min
        omega_max = 1.5 * omega_x if omega_max is None else omega_max
    omega_min, omega_max = _omega_range(omega_min, omega_max, A0, A1)
    if d_omega is None:
        d_omega = (omega_max - omega_min) / 400
    d_omega = finite_scalar("d_omega", d_omega, low=0.0, low_open=True)
    omega = np.arange(omega_min, omega_max + d_omega / 2, d_omega)
    rank = np.linalg.matrix_rank(A1)
    tau, _ = frontier(A0, A1, omega, rank)

    tau_max = 3.0 * max(float(tau.max()), 1e-12)
    candidates, per_order = {}, {}
    for p in tried:
        tau_p, lam_p = taylor_critical_delay(A0, A1, p, tau_max, steps=150)
        # A primary sign change can only lie where the frontier passes tau_p.
        if check_primary:
            d = np.sign(tau - tau_p) if math.isfinite(tau_p) else np.ones_like(tau)
            intervals = np.nonzero(d[1:] != d[:-1])[0]
        else:
            intervals = None
        found = []
        for k, lam_k, r_lo, r_hi in _sign_changes(A0, A1, omega, tau, p, intervals):
            w, t, lam = _refine(A0, A1, omega, k, lam_k, p, rank)
            # Primary: the sign change is the order-p primary crossing itself.
            prim = bool(abs(t - tau_p) <= 1e-8 * tau_p and abs(lam - lam_p) <= 1e-6 * abs(lam_p))
            found.append(Candidate(p, float(t), float(lam.imag), float(w), complex(lam),
                                   float(abs(lam.imag - w) / w), float(r_lo), float(r_hi), prim))
        candidates[p] = found
        usable = [c for c in found if c.primary or not check_primary]
        if usable:
            best = min(usable, key=lambda c: c.criterion)
            per_order[p] = (best.tau_c, best.omega_c, best.criterion, best.re_minus, best.re_plus, True)
        elif math.isfinite(tau_p):
            per_order[p] = (tau_p, abs(lam_p.imag), math.nan, math.nan, math.nan, False)
        if p in per_order and per_order[p][2] < eps:
            break
    if not per_order:
        raise ValueError(f"no primary eigenvalue of orders {tried} crosses the imaginary axis for "
                         f"tau <= {tau_max:.4g} s: no critical delay to predict")
    meeting = [p for p in per_order if per_order[p][2] < eps]
    chosen = meeting[0] if meeting else max(per_order)
    tau_c, omega_c, crit, r_lo, r_hi, on = per_order[chosen]
    return HybridPrediction(tau_c, omega_c, chosen, crit, r_lo, r_hi, bool(crit < eps), on, eps,
                            candidates, omega, tau)
