"""Delay margin of ``y' = A0 y + A1 y(t - tau)``: frequency sweep and exact pencil method.

Two independent computations of the critical delay tau_c, the smallest delay at
which a characteristic root of

    det(s I - A0 - A1 exp(-s tau)) = 0                                    (Eq. 24)

reaches the imaginary axis at ``s = j omega_c``:

* :func:`frequency_sweep` (Sec. 3.2.2-3.2.3, Eqs. 22-25; Gu, Kharitonov and Chen
  2003): the eigenvalues ``mu`` of ``(j omega I - A0)^-1 A1`` on a frequency grid,
  vectorised over all frequencies. A root ``s = j omega`` exists for the delay
  ``tau`` exactly when ``mu = exp(j omega tau)``, so crossings are where
  ``|mu| = 1``; they are found on the *sorted moduli* (continuous, whatever order
  the solver returns) and refined by Brent's method.
* :func:`delay_margin_exact`: the matrix-pencil method of Chen, Gu and Nett (1995)
  (Gu, Kharitonov and Chen 2003, Sec. 2.6): every crossing gives a unimodular
  eigenvalue ``z = exp(-j omega tau)`` of the quadratic pencil
  ``z^2 (A1 (x) I) + z (A0 (+) A0) + (I (x) A1)``, found with no frequency grid at
  all, then polished by Newton's method on Eq. (24).
"""
import dataclasses
import math

import numpy as np
import scipy.linalg
from scipy.optimize import brentq

from ._validation import finite_array, finite_scalar, square_matrix

__all__ = ["delay_system", "FrequencySweep", "frequency_sweep", "frontier", "delay_margin_exact",
           "characteristic_newton", "default_omega_range", "READINGS"]

_TWO_PI = 2.0 * math.pi

#: The two readings of the frontier tau(omega) = min_k theta_k / omega (see :func:`frontier`).
READINGS = ("paper", "phase")


def delay_system(A0, A1, require_stable=True):
    """Validate ``(A0, A1)``: finite, square, same size; stable at tau = 0 if required.

    Raises
    ------
    ValueError
        Naming the matrix at fault, or saying that ``A0 + A1`` (the controlled
        system without delay) is not Hurwitz.
    """
    A0 = square_matrix("A0", A0)
    A1 = square_matrix("A1", A1, A0.shape[0])
    if require_stable:
        abscissa = np.linalg.eigvals(A0 + A1).real.max()
        if abscissa >= 0:
            raise ValueError("the delayed system must be stable at tau = 0 (A0 + A1 Hurwitz); "
                             f"its rightmost pole has real part {abscissa:.4g}")
    return A0, A1


def default_omega_range(A0, A1):
    """A frequency interval wide enough for the crossings of the paper's systems.

    ``[1e-3 w, 4 w]`` with ``w`` the largest modulus of the poles of ``A0`` and
    ``A0 + A1``; crossings lie where ``|mu| = 1``, which needs ``|j omega I - A0|``
    no larger than ``|A1|`` in norm, so they cannot be much beyond it.
    """
    w = max(np.abs(np.linalg.eigvals(A0)).max(), np.abs(np.linalg.eigvals(A0 + A1)).max(), 1.0)
    w = max(w, np.linalg.norm(A1, 2))
    return 1e-3 * w, 4.0 * w


def _omega_range(omega_min, omega_max, A0, A1):
    lo, hi = default_omega_range(A0, A1)
    omega_min = lo if omega_min is None else finite_scalar("omega_min", omega_min, low=0.0, low_open=True)
    omega_max = hi if omega_max is None else finite_scalar("omega_max", omega_max)
    if omega_max <= omega_min:
        raise ValueError(f"omega_max must be > omega_min, got [{omega_min:g}, {omega_max:g}]")
    return omega_min, omega_max


def _low_rank(A1, rank=None):
    """``A1 = U V`` with U (n, r), V (r, n), r = rank(A1) (numpy's tolerance by default)."""
    U, s, Vh = np.linalg.svd(A1)
    r = int(np.sum(s > s.max(initial=0.0) * max(A1.shape) * np.finfo(float).eps)) if rank is None else rank
    return U[:, :r] * s[:r], Vh[:r]


def _mu(A0, A1, omega, rank=None):
    """The rank(A1) non-zero eigenvalues of (j omega I - A0)^-1 A1, shape omega.shape + (r,),
    any order.

    With ``A1 = U V`` of rank r they are the eigenvalues of the r x r matrix
    ``V (j omega I - A0)^-1 U``; r = 2 for the airfoil (two inputs), solved in closed
    form, which is what makes a fine frequency grid cheap.
    """
    n = A0.shape[0]
    omega = np.asarray(omega, dtype=float)
    U, V = _low_rank(A1, rank)
    M = 1j * omega[..., None, None] * np.eye(n) - A0
    K = V @ np.linalg.solve(M, np.broadcast_to(U, M.shape[:-1] + U.shape[-1:]))
    if K.shape[-1] == 1:
        return K[..., 0]
    if K.shape[-1] == 2:  # roots of z^2 - tr z + det, the larger one first (no cancellation)
        a, b, c, d = K[..., 0, 0], K[..., 0, 1], K[..., 1, 0], K[..., 1, 1]
        m, root = (a + d) / 2, np.sqrt(((a - d) / 2) ** 2 + b * c)
        big = np.where(np.abs(m + root) >= np.abs(m - root), m + root, m - root)
        with np.errstate(divide="ignore", invalid="ignore"):
            small = np.where(big != 0, (a * d - b * c) / big, 0.0)
        return np.stack([big, small], axis=-1)
    return np.linalg.eigvals(K)


def _reading(reading):
    if reading not in READINGS:
        raise ValueError(f"reading must be one of {READINGS}, got {reading!r}")
    return reading


def _theta(mu, reading="phase"):
    """theta_k of one eigenvalue mu_k, by the reading (see :func:`frontier`).

    ``"phase"``: theta in [0, 2 pi) with mu = |mu| exp(j theta). ``"paper"``: the
    modulus |log mu| of theta = -j^-1 log(mu) (principal logarithm), which is what
    ``min`` over the complex theta_k compares in MATLAB.
    """
    if reading == "phase":
        return np.mod(np.angle(mu), _TWO_PI)
    return np.abs(np.log(mu))


def frontier(A0, A1, omega, rank=None, reading="paper"):
    """The delay-margin function tau(omega) = min_k theta_k / omega of Sec. 3.2.3.

    The ``mu_k`` are the ``rank(A1)`` non-zero eigenvalues of ``(j omega I - A0)^-1 A1``;
    a root ``s = j omega`` of Eq. (24) exists for the delay tau exactly when some
    ``mu_k = exp(j omega tau)``. The paper defines ``theta_k = -j^-1 log(mu_k)``, which
    is complex unless ``|mu_k| = 1``; two readings of its ``min_k theta_k / omega``:

    ``"paper"`` (default)
        ``min_k |log mu_k| / omega``, the formula as printed evaluated in MATLAB,
        whose ``min`` over complex numbers compares their moduli (principal
        logarithm). It is continuous in omega and is the curve that reproduces the
        criteria of Tables 3, 6, 9 and 11, hence the default of the paper's method.
    ``"phase"``
        ``min_k mod(arg mu_k, 2 pi) / omega``: the delay at which each eigenvalue's
        phase would be reached, the textbook construction of the frequency sweep;
        it jumps where a phase wraps around.

    Where ``|mu_k| = 1`` (a crossing) ``|log mu_k| = |arg mu_k|``, so both readings
    pass through every crossing whose phase ``omega tau`` lies in [0, pi] (those of
    all the paper's tables) and give the same crossings, delay margin and, where a crossing
    exists, the same hybrid tau_c; elsewhere ``"paper" >= "phase"``. Crossings
    themselves (:func:`frequency_sweep`) are always located on the phase.

    Parameters
    ----------
    A0, A1 : (n, n) arrays
    omega : array_like
        Angular frequencies, rad/s, > 0.
    rank : int, optional
        rank(A1), computed when not given.
    reading : {"paper", "phase"}, optional

    Returns
    -------
    tau : ndarray, shape of ``omega``
    mu : ndarray, shape ``omega.shape + (rank,)``
        The non-zero eigenvalues, sorted by decreasing modulus (order-independent).

    Examples
    --------
    >>> w = np.array([0.5, 1.0, 2.0])                      # x' = -x(t - tau): mu = j / omega
    >>> frontier([[0.0]], [[-1.0]], w, reading="phase")[0].round(6).tolist()
    [3.141593, 1.570796, 0.785398]
    >>> frontier([[0.0]], [[-1.0]], w, reading="paper")[0].round(6).tolist()   # |ln|mu| + j pi/2|
    [3.433863, 1.570796, 0.858466]
    """
    A0, A1 = delay_system(A0, A1, require_stable=False)
    omega = finite_array("omega", omega)
    if np.any(omega <= 0):
        raise ValueError(f"omega (angular frequency, rad/s) must be > 0, got min {omega.min()!r}")
    return _frontier(A0, A1, omega, rank, _reading(reading))


def _frontier(A0, A1, omega, rank=None, reading="paper"):
    """:func:`frontier` on validated arrays (no checks: called in inner loops)."""
    omega = np.asarray(omega, dtype=float)
    mu = _mu(A0, A1, omega, rank)
    mu = np.take_along_axis(mu, np.argsort(-np.abs(mu), axis=-1), axis=-1)
    return np.min(_theta(mu, reading), axis=-1) / omega, mu


@dataclasses.dataclass(frozen=True)
class FrequencySweep:
    """Result of :func:`frequency_sweep`.

    Attributes
    ----------
    omega : (N,) ndarray
        The frequency grid, rad/s.
    tau : (N,) ndarray
        The frontier tau(omega) in the chosen reading (see :func:`frontier`).
    modulus : (N, r) ndarray
        ``|mu|`` sorted decreasingly; a crossing is where a column passes 1.
    crossings : (K, 2) ndarray
        Refined ``(omega, tau)`` of every imaginary-axis root in the interval,
        with tau the smallest positive delay giving it.
    tau_c, omega_c : float
        The delay margin over the interval (``inf``, ``nan`` when stable for
        every delay) and its frequency.
    stable_for_all_delays : bool
        Eq. (25): ``|mu| < 1`` over the whole interval.
    reading : str
        The reading of ``tau`` (crossings do not depend on it).
    """

    omega: np.ndarray
    tau: np.ndarray
    modulus: np.ndarray
    crossings: np.ndarray
    tau_c: float
    omega_c: float
    stable_for_all_delays: bool
    reading: str = "paper"


def frequency_sweep(A0, A1, omega_min=None, omega_max=None, n_omega=4001, reading="paper"):
    """Delay margin by frequency sweep (Eqs. 22-25), vectorised over frequencies.

    Parameters
    ----------
    A0, A1 : (n, n) array_like
        ``y' = A0 y + A1 y(t - tau)``; ``A0 + A1`` must be Hurwitz.
    omega_min, omega_max : float, optional
        The interval of interest, rad/s (0 < omega_min < omega_max); by default
        :func:`default_omega_range`.
    n_omega : int, optional
        Grid size (crossings found on it are refined to machine precision).
    reading : {"paper", "phase"}, optional
        Reading of the frontier ``tau`` returned (:func:`frontier`); the crossings,
        tau_c and omega_c are the same under both.

    Returns
    -------
    FrequencySweep

    Raises
    ------
    ValueError
        On bad matrices or interval, a system unstable at tau = 0, or an interval
        where some ``|mu| > 1`` but no crossing is bracketed (widen it).

    Examples
    --------
    >>> s = frequency_sweep([[0.0]], [[-1.0]], 0.1, 10.0)   # x' = -x(t - tau)
    >>> round(s.tau_c, 10), round(s.omega_c, 10)              # pi/2 at omega = 1
    (1.5707963268, 1.0)
    """
    A0, A1 = delay_system(A0, A1)
    omega_min, omega_max = _omega_range(omega_min, omega_max, A0, A1)
    n_omega = int(n_omega)
    if n_omega < 3:
        raise ValueError(f"n_omega must be >= 3, got {n_omega}")
    reading = _reading(reading)
    r = np.linalg.matrix_rank(A1)
    omega = np.linspace(omega_min, omega_max, n_omega)
    tau, mu = _frontier(A0, A1, omega, r, reading)
    modulus = np.abs(mu)
    crossings = []
    for k in range(r):
        d = modulus[:, k] - 1.0
        for i in np.nonzero(np.sign(d[1:]) != np.sign(d[:-1]))[0]:
            def h(w, k=k):
                return np.sort(np.abs(_mu(A0, A1, w)))[::-1][k] - 1.0
            w = brentq(h, omega[i], omega[i + 1], xtol=1e-14, rtol=4 * np.finfo(float).eps)
            m = _mu(A0, A1, w)
            crossings.append((w, _theta(m[np.argmin(np.abs(np.abs(m) - 1.0))]) / w))
    crossings = np.array(sorted(crossings, key=lambda c: c[1])).reshape(-1, 2)
    if crossings.size:
        tau_c, omega_c = float(crossings[0, 1]), float(crossings[0, 0])
        stable_all = False
    elif np.all(modulus < 1.0):
        tau_c, omega_c, stable_all = math.inf, math.nan, True
    else:
        raise ValueError(f"the interval [{omega_min:g}, {omega_max:g}] rad/s brackets no crossing "
                         "(|mu| stays > 1 somewhere without passing 1): widen it")
    return FrequencySweep(omega, tau, modulus, crossings, tau_c, omega_c, stable_all, reading)


def _det_and_gradient(A0, A1, omega, tau):
    """F = det(j omega I - A0 - A1 e^{-j omega tau}) and dF/d(omega, tau), by columns."""
    n = A0.shape[0]
    e = np.exp(-1j * omega * tau)
    M = 1j * omega * np.eye(n) - A0 - A1 * e
    dM = (1j * np.eye(n) + 1j * tau * A1 * e, 1j * omega * A1 * e)
    grads = []
    for D in dM:  # d det M = sum_j det(M with column j replaced by column j of dM)
        g = 0j
        for j in range(n):
            Mj = M.copy()
            Mj[:, j] = D[:, j]
            g += np.linalg.det(Mj)
        grads.append(g)
    return np.linalg.det(M), grads


def characteristic_newton(A0, A1, omega, tau, max_iter=20):
    """Polish an imaginary-axis root ``(omega, tau)`` of Eq. (24) by Newton's method.

    Solves the two real equations Re F = Im F = 0 of
    ``F(omega, tau) = det(j omega I - A0 - A1 exp(-j omega tau))``.
    """
    x = np.array([omega, tau], dtype=float)
    for _ in range(max_iter):
        F, (Fw, Ft) = _det_and_gradient(A0, A1, x[0], x[1])
        J = np.array([[Fw.real, Ft.real], [Fw.imag, Ft.imag]])
        step = np.linalg.solve(J, [-F.real, -F.imag])
        x += step
        if np.all(np.abs(step) <= 1e-15 * np.abs(x) + 1e-300):
            break
    return float(x[0]), float(x[1])


def delay_margin_exact(A0, A1, tol=1e-6):
    """Exact delay margin by the matrix-pencil method of Chen, Gu and Nett (1995).

    An imaginary root ``s = j omega`` for delay ``tau`` makes ``j omega`` an
    eigenvalue of ``A0 + z A1`` and ``-j omega`` one of ``A0 + z^-1 A1``, with
    ``z = exp(-j omega tau)``; hence ``det(z^2 (A1 (x) I) + z (A0 (+) A0) + I (x) A1) = 0``.
    Its unimodular eigenvalues (a 2n² generalized eigenproblem) give every
    crossing frequency without a frequency grid; each is polished by Newton's
    method on Eq. (24).

    Parameters
    ----------
    A0, A1 : (n, n) array_like
        ``A0 + A1`` must be Hurwitz.
    tol : float, optional
        Distance to the unit circle, and to the imaginary axis, accepted before polishing.

    Returns
    -------
    tau_c : float
        The delay margin (s): stable for ``0 <= tau < tau_c``; ``inf`` when stable
        for every delay.
    omega_c : float
        Angular frequency of the crossing root (rad/s); ``nan`` when ``tau_c`` is inf.

    Examples
    --------
    >>> tau_c, omega_c = delay_margin_exact([[-1.0]], [[-2.0]])   # x' = -x - 2x(t - tau)
    >>> round(tau_c, 12) == round(2 * math.pi / (3 * math.sqrt(3)), 12), round(omega_c**2, 12)
    (True, 3.0)
    """
    A0, A1 = delay_system(A0, A1)
    n = A0.shape[0]
    I = np.eye(n)
    K0, K1, K2 = np.kron(I, A1), np.kron(A0, I) + np.kron(I, A0), np.kron(A1, I)
    m = n * n
    Z, E = np.zeros((m, m)), np.eye(m)
    z = scipy.linalg.eig(np.block([[Z, E], [-K0, -K1]]), np.block([[E, Z], [Z, K2]]),
                         right=False)
    z = z[np.isfinite(z)]
    z = z[np.abs(np.abs(z) - 1.0) < tol]
    scale = max(1.0, np.abs(np.linalg.eigvals(A0)).max())
    best = (math.inf, math.nan)
    seen = []
    for zk in z:
        for s in np.linalg.eigvals(A0 + zk * A1):
            if s.imag <= 0 or abs(s.real) > tol * scale:
                continue
            omega = s.imag
            tau = np.mod(-np.angle(zk), 2 * math.pi) / omega
            if any(abs(omega - w) < 1e-9 * omega and abs(tau - t) < 1e-9 * max(tau, 1e-300)
                   for w, t in seen):
                continue
            seen.append((omega, tau))
            omega, tau = characteristic_newton(A0, A1, omega, tau)
            # The smallest delay of this crossing frequency (theta in [0, 2 pi)).
            tau = np.mod(omega * tau, 2 * math.pi) / omega
            if tau < best[0]:
                best = (float(tau), float(omega))
    return best
