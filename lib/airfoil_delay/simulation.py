"""Time integration of ``y'(t) = A0 y(t) + A1 y(t - tau)`` and measurement of its response.

The paper checks each predicted tau_c by integrating the delayed system just below
and just above it, ``tau = tau_c (1 -+ chi)`` (Sec. 4.1, Figs. 4 and 11).

:func:`simulate` uses the method of steps: on each interval ``[k tau, (k + 1) tau]``
the delayed term is a known function, the dense output of the previous interval,
and the resulting ODE is solved by the 8th-order Dormand-Prince method (DOP853,
``scipy.integrate.solve_ivp``) with its 7th-order dense output. Every interval
starts at a breaking point of the solution, where the derivative jumps (from the
jump of the history at t = 0), so no step straddles a discontinuity.
"""
import dataclasses
import math

import numpy as np
from scipy.integrate import solve_ivp

from ._validation import finite_array, finite_scalar
from .system import DelaySystem

__all__ = ["Simulation", "simulate", "Oscillation", "measure_oscillation", "default_y0"]


@dataclasses.dataclass(frozen=True)
class Simulation:
    """Result of :func:`simulate`.

    Attributes
    ----------
    t : (N,) ndarray
        Output times, s (uniform, step ``dt``, from 0 to ``t_end``).
    y : (N, n) ndarray
        The state at those times (for the airfoil ``[h, alpha, h_dot, alpha_dot]``).
    tau : float
    rtol, atol : float
        Tolerances of the integrator.
    u : (N, m) ndarray or None
        The control effort ``u(t) = -G y(t - tau)`` when the gain ``G`` was given
        (the delayed state from the integrator's dense output, not interpolated).
    """

    t: np.ndarray
    y: np.ndarray
    tau: float
    rtol: float
    atol: float
    u: np.ndarray = None


#: Largest number of delay intervals ``t_end / tau`` integrated (one DOP853 run each).
MAX_INTERVALS = 20_000


def default_y0(n, displacements=None):
    """The small displacement disturbance: 1e-3 on the first ``displacements`` states
    (``n // 2`` by default, a second-order model's), 0 on the others."""
    y0 = np.zeros(n)
    y0[: n // 2 if displacements is None else displacements] = 1e-3
    return y0


def simulate(A0, A1, tau, t_end, y0=None, dt=None, history=None, rtol=1e-10, atol=1e-14, G=None):
    """Integrate the linear delay equation from ``t = 0`` to ``t_end``.

    Parameters
    ----------
    A0, A1 : (n, n) array_like
    tau : float
        Delay, s (>= 0; 0 integrates ``y' = (A0 + A1) y``).
    t_end : float
        Final time, s (> 0).
    y0 : (n,) array_like, optional
        State at t = 0; by default :func:`default_y0` (a small displacement).
    dt : float, optional
        Output step, s (default ``t_end / 4000``).
    history : callable or (n,) array_like, optional
        ``y(t)`` for ``t < 0``: a function of t returning an (n,) array, or a
        constant; by default zero (the disturbance appears at t = 0).
    rtol, atol : float, optional
        Tolerances of DOP853 on every interval.
    G : (m, n) array_like, optional
        The feedback gain of the loop (``A1 = -B G``): the result then holds the
        control effort ``u(t) = -G y(t - tau)``.

    Returns
    -------
    Simulation

    Raises
    ------
    ValueError
        On tau < 0, t_end <= 0, dt not in (0, t_end], rtol or atol not in (0, 1),
        y0 or history of the wrong length or not finite (a history function is
        checked at every call), or work beyond :data:`MAX_INTERVALS` delay intervals.

    Examples
    --------
    >>> s = simulate([[0.0]], [[-1.0]], 1.0, 3.0, y0=[1.0], history=[1.0], dt=0.5)
    >>> round(float(s.y[-1, 0]), 10)          # x' = -x(t - 1), x = 1 for t <= 0: -1/6
    -0.1666666667
    >>> s = simulate([[0.0]], [[-1.0]], 1.0, 3.0, y0=[1.0], history=[1.0], dt=0.5, G=[[1.0]])
    >>> s.u[:3, 0].tolist()                   # u = -G x(t - 1): the history, then 1 - t
    [-1.0, -1.0, -1.0]
    """
    A0, A1 = DelaySystem(A0, A1, require_stable=False)
    n = A0.shape[0]
    tau = finite_scalar("tau", tau, low=0.0)
    t_end = finite_scalar("t_end", t_end, low=0.0, low_open=True)
    dt = t_end / 4000 if dt is None else finite_scalar("dt", dt, low=0.0, low_open=True,
                                                        high=t_end)
    if t_end / dt > 1e7:
        raise ValueError(f"dt = {dt:g} s gives more than 1e7 output samples on [0, {t_end:g}] s")
    rtol = finite_scalar("rtol", rtol, low=0.0, low_open=True, high=1.0, high_open=True)
    atol = finite_scalar("atol", atol, low=0.0, low_open=True, high=1.0, high_open=True)
    if tau > 0 and t_end / tau > MAX_INTERVALS:
        raise ValueError(f"t_end / tau = {t_end / tau:.3g} delay intervals, more than {MAX_INTERVALS}: "
                         "shorten t_end, or take tau = 0 for a delay this small")
    y0 = default_y0(n) if y0 is None else finite_array("y0", y0, ndim=1)
    if y0.shape != (n,):
        raise ValueError(f"y0 must have {n} entries (one per state), got {y0.shape[0]}")
    if history is None:
        past = lambda t: np.zeros(n)  # noqa: E731
    elif callable(history):
        def past(t):
            value = finite_array("history(t)", history(t), ndim=1)
            if value.shape != (n,):
                raise ValueError(f"history(t) must return {n} entries, got shape {value.shape}")
            return value
    else:
        h = finite_array("history", history, ndim=1)
        if h.shape != (n,):
            raise ValueError(f"history must have {n} entries, got {h.shape[0]}")
        past = lambda t: h  # noqa: E731
    if G is not None:
        G = finite_array("G", G, ndim=2)
        if G.shape[1] != n:
            raise ValueError(f"G must have {n} columns (one per state), got shape {G.shape}")
    t_out = np.arange(0.0, t_end + dt / 2, dt)
    y_out = np.empty((t_out.size, n))

    # A response decaying into the subnormals makes DOP853's error norm 0/0 (harmless:
    # the step is accepted); the result is checked for finiteness below instead.
    with np.errstate(invalid="ignore", divide="ignore", under="ignore"):
        y_out, pieces = _integrate(A0, A1, tau, t_end, y0, past, t_out, y_out, rtol, atol,
                                   keep=G is not None)
    if not np.all(np.isfinite(y_out)):
        raise ValueError("the response overflowed (it grows faster than floating point can hold): "
                         "shorten t_end")
    u = None
    if G is not None:
        lagged = y_out if tau == 0 else np.array([_state_at(t - tau, pieces, past) for t in t_out])
        u = -lagged @ G.T
    return Simulation(t_out, y_out, tau, rtol, atol, u)


def _state_at(t, pieces, past):
    """y(t) from the history (t < 0) or the dense output of the interval holding t."""
    if t < 0:
        return past(t)
    for start, stop, dense in pieces:
        if start <= t <= stop:
            return dense(t)
    return pieces[-1][2](t)


def _integrate(A0, A1, tau, t_end, y0, past, t_out, y_out, rtol, atol, keep=False):
    """The method of steps: one DOP853 run per delay interval, the previous run's dense
    output giving the delayed term; ``keep`` returns every interval's dense output too."""
    if tau == 0:
        sol = solve_ivp(lambda t, y: (A0 + A1) @ y, (0.0, t_end), y0, method="DOP853",
                        t_eval=t_out, rtol=rtol, atol=atol)
        return sol.y.T, []

    start, y, k = 0.0, y0, 0
    pieces = []  # (start, stop, dense output) of every interval
    previous = None  # dense output of the previous interval: the delayed term
    while start < t_end:
        stop = min((k + 1) * tau, t_end)
        if previous is None:
            def rhs(t, y):
                return A0 @ y + A1 @ past(t - tau)
        else:
            def rhs(t, y, lag=previous):
                return A0 @ y + A1 @ lag(t - tau)
        sol = solve_ivp(rhs, (start, stop), y, method="DOP853", dense_output=True,
                        rtol=rtol, atol=atol)
        if not sol.success:
            size = np.abs(y).max()
            why = (f"the response has decayed to {size:.1e}, where DOP853's error norm "
                   "underflows: shorten t_end" if size < 1e-100 else sol.message)
            raise ValueError(f"integration failed on [{start:g}, {stop:g}] s: {why}")
        previous = sol.sol
        if keep:
            pieces.append((start, stop, sol.sol))
        inside = (t_out >= start) & (t_out <= stop)
        if inside.any():  # a delay shorter than the output step has intervals without samples
            y_out[inside] = sol.sol(t_out[inside]).T
        start, y, k = stop, sol.y[:, -1], k + 1
    return y_out, pieces


@dataclasses.dataclass(frozen=True)
class Oscillation:
    """Growth rate and angular frequency of a response (see :func:`measure_oscillation`).

    Attributes
    ----------
    sigma : float
        Exponential growth (> 0) or decay (< 0) rate of the envelope, 1/s.
    omega : float
        Angular frequency, rad/s.
    t_extrema, amplitudes : ndarrays
        The refined extrema used.
    """

    sigma: float
    omega: float
    t_extrema: np.ndarray
    amplitudes: np.ndarray


def measure_oscillation(t, x, t_start=0.0):
    """Measure the growth rate and frequency of an oscillating signal from its extrema.

    The local extrema of ``x`` after ``t_start`` are refined by parabolic
    interpolation; their spacing is half a period, and the slope of
    ``log |x_extremum|`` against time the growth rate (least squares).

    Parameters
    ----------
    t, x : (N,) array_like
        Uniformly sampled signal.
    t_start : float, optional
        Ignore the transient before this time.

    Returns
    -------
    Oscillation

    Raises
    ------
    ValueError
        If fewer than four extrema are found after ``t_start``.
    """
    t = finite_array("t", t, ndim=1)
    x = finite_array("x", x, ndim=1)
    if t.shape != x.shape:
        raise ValueError("t and x must have the same length")
    t_start = finite_scalar("t_start", t_start)
    keep = t >= t_start
    if keep.sum() < 5:
        end = f" (the signal ends at {t[-1]:g} s)" if t.size else ""
        raise ValueError(f"fewer than 5 samples after t_start = {t_start:g} s{end}")
    t, x = t[keep], x[keep]
    h = t[1] - t[0]
    if not h > 0 or not np.allclose(np.diff(t), h, rtol=1e-6, atol=0):
        raise ValueError("t must be increasing and uniformly sampled")
    i = np.nonzero(((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:])) | ((x[1:-1] < x[:-2]) & (x[1:-1] <= x[2:])))[0] + 1
    if i.size < 4:
        raise ValueError(f"fewer than 4 extrema after t = {t_start:g} s: lengthen the response")
    a, b, c = x[i - 1], x[i], x[i + 1]
    den = a - 2 * b + c
    shift = np.where(den != 0, 0.5 * (a - c) / np.where(den != 0, den, 1.0), 0.0)
    t_ext = t[i] + shift * h
    amp = np.abs(b - 0.25 * (a - c) * shift)
    omega = math.pi / np.mean(np.diff(t_ext))
    sigma = np.polyfit(t_ext, np.log(amp), 1)[0]
    return Oscillation(float(sigma), float(omega), t_ext, amp)
