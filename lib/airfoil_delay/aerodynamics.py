"""Theodorsen's circulation function and R. T. Jones' rational approximation of it.

The paper's model (Sec. 2) is Theodorsen's (1935) with the circulation function
C(k) = 1. Unsteady aerodynamics multiply the circulatory part of the load (Eqs. 2-3:
the terms in ``2 V (V alpha + h_dot + b (1/2 - a) alpha_dot)``) by C:

* :func:`theodorsen` -- the exact function of the reduced frequency k = omega b / V,
  ``C(k) = H1(k) / (H1(k) + j H0(k))`` with Hankel functions of the second kind, valid
  for harmonic motion, that is on the imaginary axis ``s = j omega``;
* :func:`theodorsen_laplace` -- its analytic continuation in the Laplace variable
  ``p = s b / V``, ``C(p) = K1(p) / (K0(p) + K1(p))`` (modified Bessel functions; the
  plane cut along the negative real axis), equal to :func:`theodorsen` at ``p = j k``:
  the damped roots of the unsteady aeroelastic equation are its zeros off the axis;
* :data:`JONES` and :func:`rational` -- R. T. Jones' two-lag approximation of Wagner's
  indicial function, ``phi(s) = 1 - 0.165 exp(-0.0455 s) - 0.335 exp(-0.3 s)`` (s the
  reduced time V t / b), whose Laplace transform gives
  ``C(p) = 1 - sum_i A_i p / (p + beta_i)``: a finite-state model with two aerodynamic
  lag states (R. T. Jones, Operational treatment of the nonuniform-lift theory in
  airplane dynamics, NACA Report 667, 1938; discussed by Brunton and Rowley 2013, the
  paper's reference on state-space forms of Theodorsen's model). With no lag terms,
  ``C = 1``: the paper's model exactly.

Examples
--------
>>> round(complex(theodorsen(0.1)).real, 4), round(complex(theodorsen(0.1)).imag, 4)
(0.8319, -0.1723)
"""
import numpy as np
import scipy.special

from ._validation import finite_array

__all__ = ["theodorsen", "theodorsen_laplace", "JONES", "rational"]

#: Beyond this |k| or |p| Theodorsen's function is 1/2 + 1/(8 p) to rounding (scipy's K fails near 1e10).
_LARGE = 1e8

#: R. T. Jones' coefficients ``((A_1, beta_1), (A_2, beta_2))``: C(p) = 1 - sum A p / (p + beta).
JONES = ((0.165, 0.0455), (0.335, 0.3))


def theodorsen(k):
    """Theodorsen's function ``C(k) = H1(k) / (H1(k) + j H0(k))`` (Hankel, second kind).

    Parameters
    ----------
    k : float or array_like
        Reduced frequency ``omega b / V``, >= 0 (``C(0) = 1``, the quasi-steady limit).

    Returns
    -------
    complex or complex ndarray, the shape of ``k``.
    """
    k = finite_array("k", k)
    if np.any(k < 0):
        raise ValueError("k must be >= 0 (the reduced frequency omega b / V of a harmonic motion)")
    small, large = k < 1e-100, k > _LARGE  # C = 1 - O(k log k) and 1/2 - j / (8 k) + O(k^-2): to rounding
    safe = np.where(small | large, 1.0, k)
    # exponentially scaled Hankel functions: the common factor exp(j k) cancels, none overflows
    h1, h0 = scipy.special.hankel2e(1, safe), scipy.special.hankel2e(0, safe)
    big = np.where(large, k, 1.0)
    return _value(np.where(small, 1.0 + 0j, np.where(large, 0.5 - 0.125j / big, h1 / (h1 + 1j * h0))))


def theodorsen_laplace(p, slope=False):
    """Theodorsen's function continued to the Laplace variable: ``K1(p) / (K0(p) + K1(p))``.

    Parameters
    ----------
    p : complex or array_like
        ``s b / V``, off the closed negative real axis (the cut) and not 0
        (``C -> 1`` as ``p -> 0``; ``p = 0`` gives 1).
    slope : bool, optional
        Also return ``dC/dp`` (``K0' = -K1``, ``K1' = -K0 - K1 / p``; nan at p = 0).

    Returns
    -------
    complex ndarray, the shape of ``p`` (and its slope).
    """
    p = np.asarray(p, dtype=complex)
    if not np.all(np.isfinite(p)):
        raise ValueError("p must be finite")
    if np.any((p.real <= 0) & (p.imag == 0) & (p != 0)):
        raise ValueError("p must be off the negative real axis (the branch cut of Theodorsen's function)")
    # |p| large or tiny: the asymptotic forms, exact to rounding there (K0 ~ -ln(p / 2) - gamma,
    # K1 ~ 1 / p near 0; Hankel's expansions at infinity), where scipy's K overflows or fails
    r = np.abs(p)
    small, large = (r < 1e-100) & (p != 0), r > _LARGE
    mid = ~(small | large) & (p != 0)
    safe = np.where(mid, p, 1.0)
    # exponentially scaled K: the factor exp(p) cancels in C and in its slope
    k1, k0 = scipy.special.kve(1, safe), scipy.special.kve(0, safe)
    tiny, huge = np.where(small, p, 1.0), np.where(large, p, 1.0)
    log_term = np.log(tiny / 2) + np.euler_gamma
    c = np.where(mid, k1 / (k0 + k1), np.where(large, 0.5 + 0.125 / huge, np.where(small, 1.0 + tiny * log_term, 1.0)))
    if not slope:
        return _value(c)
    # K0' = -K1, K1' = -K0 - K1 / p give dC/dp = C - (1 - C) - C (1 - C) / p, 1 - C = K0 / (K0 + K1):
    # no cancellation, where the quotient rule on K0, K1 loses every digit near p = 0
    d = k0 / (k0 + k1)
    dc = np.where(mid, c - d - c * d / safe,
                  np.where(large, -0.125 / huge ** 2, np.where(small, log_term + 1.0, np.nan)))
    return _value(c), _value(dc)


def rational(p, lags=JONES, slope=False):
    """``1 - sum_i A_i p / (p + beta_i)`` for ``lags = ((A_i, beta_i), ...)`` (Jones by default;
    ``lags=()`` gives 1, the quasi-steady model); with ``slope`` also ``dC/dp``."""
    p = np.asarray(p, dtype=complex)
    c, dc = np.ones(p.shape, dtype=complex), np.zeros(p.shape, dtype=complex)
    for A, beta in lags:
        c = c - A * p / (p + beta)
        dc = dc - A * beta / (p + beta) ** 2
    return (_value(c), _value(dc)) if slope else _value(c)


def _value(c):
    return c[()] if c.ndim == 0 else c
