"""The computations behind the paper's figures, returned as plain arrays.

Each function gathers what one figure draws, so that notebooks only call it and
plot; :mod:`airfoil_delay.paper.figures` draws the result.
"""
import dataclasses
import math

import numpy as np

from .._progress import progress
from ..delay import delay_margin_exact, frontier
from ..hybrid import critical_delay_hybrid
from ..lqr import design_lqr
from ..model import state_space
from ..placement import paper_poles, perturbed_poles, place_knv0
from ..simulation import measure_oscillation, simulate
from ..spectrum import dde_roots, track_dde_roots
from ..taylor import taylor_eigenvalues, track_primary

__all__ = ["Fig3Data", "fig3_data", "Fig5Data", "fig5_data", "Fig6Data", "fig6_data",
           "ResponseData", "response_data", "PerturbationData", "perturbation_data",
           "ParametricData", "parametric_data"]


@dataclasses.dataclass(frozen=True)
class Fig3Data:
    """Frontier, Taylor branches and exact primary branches in the (tau, omega) plane.

    ``tau_frontier`` is the frontier in the paper's reading and ``tau_phase`` in the
    phase reading (:func:`airfoil_delay.delay.frontier`); ``taylor[p]`` is
    ``(tau, omega)`` of every finite Taylor eigenvalue of positive imaginary part on
    the delay grid (points, as branches cross); ``exact`` the imaginary parts of the
    primary roots of Eq. (24) on the same grid; ``predictions[p]`` the hybrid
    prediction of order p (None where there is none).
    """

    omega: np.ndarray
    tau_frontier: np.ndarray
    taus: np.ndarray
    taylor: dict
    exact: np.ndarray
    predictions: dict
    omega_0: np.ndarray
    tau_exact: float
    omega_exact: float
    tau_phase: np.ndarray = None


def fig3_data(A0, A1, orders=(3, 5, 6), tau_max=0.04, omega_max=100.0, n_tau=401, n_omega=4000,
              d_omega=None):
    """Data of Fig. 3 (and Fig. 9) for one delayed system (predictions on a grid of
    step ``d_omega``, by default the predictor's)."""
    omega = np.linspace(omega_max / n_omega, omega_max, n_omega)
    tau_f, _ = frontier(A0, A1, omega, reading="paper")
    tau_phase, _ = frontier(A0, A1, omega, reading="phase")
    taus = np.linspace(0.0, tau_max, n_tau)
    taylor, predictions = {}, {}
    for p in orders:
        lam = taylor_eigenvalues(A0, A1, taus, p)
        t = np.broadcast_to(taus[:, None], lam.shape)
        keep = np.isfinite(lam) & (lam.imag > 0) & (lam.imag < omega_max)
        taylor[p] = (t[keep], lam.imag[keep])
        try:
            predictions[p] = critical_delay_hybrid(A0, A1, order=p, d_omega=d_omega)
        except ValueError:
            predictions[p] = None
    exact = track_dde_roots(A0, A1, taus[::4])
    tau_x, omega_x = delay_margin_exact(A0, A1)
    w0 = np.linalg.eigvals(A0 + A1)
    return Fig3Data(omega, tau_f, taus, taylor, exact, predictions, np.sort(w0.imag[w0.imag > 0]),
                    tau_x, omega_x, tau_phase)


@dataclasses.dataclass(frozen=True)
class Fig5Data:
    """The primary eigenvalues versus tau: Taylor (order p) and exact.

    ``taylor`` and ``exact`` are (N, 2) arrays of the eigenvalues of positive
    imaginary part of modes I and II (mode I: the one that becomes unstable).
    """

    taus: np.ndarray
    order: int
    taylor: np.ndarray
    exact: np.ndarray
    tau_exact: float


def _upper_modes(path):
    """The two branches of positive imaginary part; mode I (column 0) ends rightmost."""
    up = path[:, path[0].imag > 0]
    return up[:, np.argsort(-up[-1].real)]


def fig5_data(A0, A1, order=6, tau_max=0.04, n_tau=201):
    """Data of Fig. 5 (and Fig. 10) for one delayed system."""
    taus = np.linspace(0.0, tau_max, n_tau)
    taylor = _upper_modes(track_primary(A0, A1, taus, order))
    exact = track_dde_roots(A0, A1, taus)
    exact = exact[:, exact[0].imag > 0]
    # Label the exact branches like the Taylor ones (same start points).
    order_x = [int(np.argmin(np.abs(exact[0] - t))) for t in taylor[0]]
    return Fig5Data(taus, order, taylor, exact[:, order_x], delay_margin_exact(A0, A1)[0])


@dataclasses.dataclass(frozen=True)
class Fig6Data:
    """Poles and critical delays over the speed for several LQR weightings.

    For each case: ``poles[case]`` (N, 2) controlled poles [lambda_1, lambda_3]
    (positive imaginary part); ``hybrid[case]`` and ``exact[case]`` (N, 2) arrays
    of (tau_c, omega_c); ``orders[case]`` (N,) the Taylor order of each hybrid prediction
    (0 where none); ``uncontrolled`` (N, 2) the uncontrolled poles.
    """

    speeds: np.ndarray
    cases: tuple
    poles: dict
    uncontrolled: np.ndarray
    hybrid: dict
    exact: dict
    orders: dict = None


def fig6_data(cases=(1, 2, 3, 4), speeds=tuple(range(25, 61)), params=None):
    """Data of Fig. 6: the four Table 7 weightings over V = 25..60 m/s."""
    speeds = np.asarray(speeds, dtype=float)
    poles, hybrid, exact, orders = {}, {}, {}, {}
    uncontrolled = None
    for case in cases:
        P, H, S, U, O = [], [], [], [], []
        for V in speeds:
            d = design_lqr(V, case, params)
            A0, A1 = d.system
            P.append(d.lambda_controlled)
            U.append(d.lambda_uncontrolled)
            S.append((A0, A1))
            try:
                r = critical_delay_hybrid(A0, A1)
                H.append((r.tau_c, r.omega_c))
                O.append(r.order)
            except ValueError:
                H.append((math.nan, math.nan))
                O.append(0)
        X = delay_margin_exact(np.array([a for a, _ in S]), np.array([b for _, b in S]))  # every speed at once
        poles[case], hybrid[case], exact[case] = np.array(P), np.array(H), np.stack(X, axis=-1)
        orders[case] = np.array(O)
        uncontrolled = np.array(U)
    return Fig6Data(speeds, tuple(cases), poles, uncontrolled, hybrid, exact, orders)


@dataclasses.dataclass(frozen=True)
class ResponseData:
    """Responses just below and above the critical delay (Figs. 4 and 11).

    Attributes
    ----------
    tau_c : float
        The critical delay the responses bracket (the hybrid prediction).
    tau_exact : float
        The exact critical delay.
    chi : float
    below, above : Simulation
        At ``tau_c (1 - chi)`` and ``tau_c (1 + chi)``.
    measured_below, measured_above : Oscillation
        Growth rate and frequency measured on h after the transient.
    root_below, root_above : complex
        The rightmost characteristic root of Eq. (24) at those delays.
    """

    tau_c: float
    tau_exact: float
    chi: float
    below: object
    above: object
    measured_below: object
    measured_above: object
    root_below: complex
    root_above: complex


def response_data(A0, A1, chi=0.01, t_end=2.0, tau_c=None, order=None, y0=None):
    """Integrate at ``tau_c (1 -+ chi)`` and measure the responses (Sec. 4.1).

    ``tau_c`` defaults to the hybrid prediction of the given Taylor ``order``
    (``None``: the lowest of 3..6 meeting eps).
    """

    if tau_c is None:
        tau_c = critical_delay_hybrid(A0, A1, order=order).tau_c
    out = {}
    for name, tau in (("below", tau_c * (1 - chi)), ("above", tau_c * (1 + chi))):
        sim = simulate(A0, A1, tau, t_end, y0=y0)
        out[name] = sim
        out[f"measured_{name}"] = measure_oscillation(sim.t, sim.y[:, 0], t_start=t_end / 4)
        root = dde_roots(A0, A1, tau, n_roots=1)[0]
        out[f"root_{name}"] = complex(root.real, abs(root.imag))
    return ResponseData(tau_c=tau_c, tau_exact=delay_margin_exact(A0, A1)[0], chi=chi, **out)


@dataclasses.dataclass(frozen=True)
class PerturbationData:
    """Fig. 7 and Fig. 8: pole-placement gains under tiny pole perturbations.

    For each epsilon, ``(1 + epsilon) lambda_{1,2}`` is placed (KNV method 0, 5
    sweeps as MATLAB) twice: with the SVD bases as numpy returns them
    (``deterministic``) and with those bases randomly rotated (``rotated``), which
    stands for the arbitrary bases another LAPACK build or a tiny change of the
    poles can produce.
    """

    epsilon: np.ndarray
    omega_0: float
    gains: dict
    tau_c: dict
    omega_c: dict

    def delta_omega(self, kind):
        """Delta omega_c = (omega_c - omega_0) / omega_0 of Sec. 4.3."""
        return (self.omega_c[kind] - self.omega_0) / self.omega_0

    def groups(self, kind="rotated"):
        """+1 where Delta omega_c > 0 (family V+), -1 elsewhere (V-)."""
        return np.where(self.delta_omega(kind) > 0, 1, -1)

    def summary(self, kind):
        """One line: the size and tau_c range of each group."""
        g, tau = self.groups(kind), self.tau_c[kind]
        parts = [f"{name}: {np.sum(g == s)} gains, tau_c {tau[g == s].min():.4f}-{tau[g == s].max():.4f} s"
                 for s, name in ((-1, "V-"), (1, "V+")) if np.any(g == s)]
        return f"{kind}: " + "; ".join(parts)


def perturbation_data(V=30.0, gamma=-1.0, n=100, eps_max=1e-8, sweeps=5, seed=0, params=None):
    """Data of Figs. 7 and 8."""

    A, B = state_space(V, params)
    poles = paper_poles(A, gamma)
    rng = np.random.default_rng(seed)
    eps = np.linspace(-eps_max, eps_max, n)
    gains, tau, omega = {}, {}, {}
    for kind in ("deterministic", "rotated"):
        G = [place_knv0(A, B, perturbed_poles(poles, e), sweeps,
                        rotate=rng if kind == "rotated" else None).G for e in eps]
        G = np.array(G)
        tau[kind], omega[kind] = delay_margin_exact(A, -B @ G)  # all gains at once (batched)
        gains[kind] = G
    return PerturbationData(eps, float(abs(poles[0].imag)), gains, tau, omega)


@dataclasses.dataclass(frozen=True)
class ParametricData:
    """Fig. 13: (tau_c, omega_c) of many pole placements over speeds and gammas."""

    V: np.ndarray
    gamma: np.ndarray
    tau_c: np.ndarray
    omega_c: np.ndarray
    sample: np.ndarray
    hybrid_tau: np.ndarray

    def summary(self):
        """Lines: the tau_c range per gamma, and the hybrid check on the sample."""
        lines = [f"{self.tau_c.size} cases"]
        for g in np.unique(self.gamma)[::-1]:
            sel = self.gamma == g
            lines.append(f"gamma = {g:+.1f}: tau_c from {self.tau_c[sel].min():.4f} to "
                         f"{self.tau_c[sel].max():.4f} s")
        rel = np.abs(self.hybrid_tau - self.tau_c[self.sample]) / self.tau_c[self.sample]
        lines.append(f"hybrid against exact on {self.sample.size} cases: median |diff| / tau_c = "
                     f"{np.nanmedian(rel):.1e}, max = {np.nanmax(rel):.1e}")
        return "\n".join(lines)


def parametric_data(gammas=(-0.5, -1.0, -2.0), speeds=np.linspace(25, 60, 50), starts=100,
                    sweeps=5, seed=0, n_check=30, params=None):
    """Data of Fig. 13: ``len(gammas) * len(speeds) * starts`` placements (15,000 by default).

    Each case is a KNV method-0 placement from randomly rotated bases (5 sweeps)
    and its exact delay margin; the hybrid predictor is checked on ``n_check``
    cases drawn at random.
    """

    rng = np.random.default_rng(seed)
    cases = [(g, float(V)) for g in gammas for V in speeds]
    Vs, gs, A0s, A1s = [], [], [], []
    for g, V in progress(cases, "Fig. 13 speeds x gammas", min_items=10):
        A, B = state_space(V, params)
        poles = paper_poles(A, g)
        G = place_knv0(A, B, poles, sweeps, rotate=rng, starts=int(starts)).G  # all starts at once
        Vs += [V] * len(G)
        gs += [g] * len(G)
        A0s.append(np.broadcast_to(A, (len(G),) + A.shape))
        A1s.append(-B @ G)
    A0s, A1s = np.concatenate(A0s), np.concatenate(A1s)
    taus, omegas = delay_margin_exact(A0s, A1s)  # the 15,000 margins at once (batched)
    sample = rng.choice(len(taus), size=min(n_check, len(taus)), replace=False)
    hybrid = []
    for k in sample:
        try:
            hybrid.append(critical_delay_hybrid(A0s[k], A1s[k]).tau_c)
        except ValueError:
            hybrid.append(math.nan)
    return ParametricData(np.array(Vs), np.array(gs), np.array(taus), np.array(omegas),
                          np.asarray(sample), np.array(hybrid))
