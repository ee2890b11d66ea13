"""Independent reference computations, used to check the library and the errata.

They share no code path with :mod:`airfoil_delay.model` and :mod:`airfoil_delay.lqr`:

* eigenvalues as roots of the quartic ``det(lambda^2 M + lambda C + K)`` built
  entry by entry from Eqs. (2)-(3) (not from the state-space matrix),
* the LQR gain from the stable invariant subspace of the Hamiltonian matrix
  (MacFarlane 1963; Potter 1966), not from a Riccati solver.
"""
import math

import numpy as np

from .parameters import AirfoilParameters

__all__ = ["quadratic_coefficients", "eigenvalues_quartic", "closed_loop_quartic",
           "lqr_gain_hamiltonian"]


def quadratic_coefficients(V, params=None):
    """Polynomial entries of ``P(lambda) = lambda^2 M + lambda C + K``, from Eqs. (1)-(3).

    The lift and moment (2)-(3) are expanded by hand here, independently of the
    matrices (5)-(7) of :mod:`airfoil_delay.model`.

    Returns
    -------
    (2, 2, 3) ndarray
        ``P[i, j]`` as coefficients ``[lambda^2, lambda, 1]``.
    """
    p = params or AirfoilParameters()
    a, b, V = p.a_bar, p.b, float(V)
    L = math.pi * p.rho_a * b * p.s_p      # L_qs = L (b(h'' + V a' - b a a'') + 2V(V alpha + h' + b(1/2 - a) alpha'))
    T = math.pi * p.rho_a * b ** 2 * p.s_p  # T_qs = T (b a h'' - V b (1/2 - a) a' - b^2 (1/8 + a^2) a'' + 2V(1/2 + a)(...))
    xa = p.x_cg - (1 + a) * b
    Ia = p.m * xa ** 2 + p.I_cg
    P = np.zeros((2, 2, 3))
    # Row h:  m h'' + m xa alpha'' + c_h h' + k_h h + L_qs = 0
    P[0, 0] = [p.m + L * b, p.c_h + 2 * V * L, p.k_h]
    P[0, 1] = [p.m * xa - L * b * b * a, L * (b * V + 2 * V * b * (0.5 - a)), 2 * V * V * L]
    # Row alpha:  m xa h'' + Ia alpha'' + c_a alpha' + k_a alpha - T_qs = 0
    P[1, 0] = [p.m * xa - T * b * a, -2 * V * (0.5 + a) * T, 0.0]
    P[1, 1] = [Ia + T * b * b * (1 / 8 + a * a),
               p.c_alpha + T * (V * b * (0.5 - a) - 2 * V * (0.5 + a) * b * (0.5 - a)),
               p.k_alpha - 2 * V * V * (0.5 + a) * T]
    return P


def _quartic_roots(P):
    det = np.polysub(np.polymul(P[0, 0], P[1, 1]), np.polymul(P[0, 1], P[1, 0]))
    return np.roots(det)


def eigenvalues_quartic(V, params=None):
    """The four eigenvalues of Eq. (8) as roots of ``det P(lambda)``."""
    return _quartic_roots(quadratic_coefficients(V, params))


def closed_loop_quartic(V, f, g, params=None):
    """Poles of the controlled airfoil without delay, ``M x'' + C x' + K x = -M(f^T x' + g^T x)``.

    With ``b = M`` (Eq. 9) this is ``det(lambda^2 M + lambda (C + M f^T) + K + M g^T) = 0``.
    """
    P = quadratic_coefficients(V, params)
    Mq = P[:, :, 0]
    Fb, Gb = Mq @ np.asarray(f, float).T, Mq @ np.asarray(g, float).T
    Pc = P.copy()
    Pc[:, :, 1] += Fb
    Pc[:, :, 2] += Gb
    return _quartic_roots(Pc)


def lqr_gain_hamiltonian(A, B, Q, R):
    """LQR gain ``R^-1 B^T P`` with ``P`` from the Hamiltonian's stable subspace.

    ``H = [[A, -B R^-1 B^T], [-Q, -A^T]]``; with ``[U1; U2]`` spanning the
    eigenvectors of its n eigenvalues of negative real part, ``P = U2 U1^-1``.
    """
    A, B, Q, R = (np.asarray(x, dtype=float) for x in (A, B, Q, R))
    n = A.shape[0]
    Rinv = np.linalg.inv(R)
    H = np.block([[A, -B @ Rinv @ B.T], [-Q, -A.T]])
    w, vecs = np.linalg.eig(H)
    stable = vecs[:, w.real < 0]
    if stable.shape[1] != n:
        raise ValueError("the Hamiltonian matrix has eigenvalues on the imaginary axis")
    P = np.real(stable[n:] @ np.linalg.inv(stable[:n]))
    return Rinv @ B.T @ (P + P.T) / 2
