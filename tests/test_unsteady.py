"""Unsteady aerodynamics (issue 13): Theodorsen's exact C(k), R. T. Jones' finite-state
model, flutter and the delay margin of the paper's controllers on each."""
import math

import numpy as np
import pytest
import scipy.special
from airfoil_delay import (
    JONES,
    AirfoilParameters,
    aerodynamic_matrices,
    aerodynamic_parts,
    controlled_delay_margin,
    delay_free_stable,
    delay_margin_exact,
    design_lqr,
    dynamic_matrix,
    flutter_speed,
    model,
    simulate,
    state_space,
    system_matrices,
    theodorsen,
    theodorsen_laplace,
    unsteady,
    unsteady_roots,
)
from airfoil_delay.aerodynamics import rational
from scipy.optimize import brentq


def test_theodorsen_function_and_its_continuation():
    k = np.array([0.0, 0.01, 0.1, 0.5, 1.0, 10.0])
    c = theodorsen(k)
    assert c[0] == 1.0
    assert round(c[2].real, 4) == 0.8319 and round(c[2].imag, 4) == -0.1723  # the tabulated C(0.1)
    np.testing.assert_allclose(theodorsen_laplace(1j * k[1:]), c[1:], rtol=1e-13)
    assert abs(theodorsen(1e4) - 0.5) < 1e-4  # C -> 1/2 at high frequency
    # Jones' rational function approximates C to 2 % on the axis and is 1 without lags
    np.testing.assert_allclose(rational(1j * k[1:]), c[1:], atol=0.02)
    assert np.all(rational(1j * k, lags=()) == 1.0)
    for bad in (-0.1, math.nan, 1j):
        with pytest.raises(ValueError, match="k"):
            theodorsen(bad)
    with pytest.raises(ValueError, match="cut"):
        theodorsen_laplace(-1.0)


def test_the_paper_model_split_as_theodorsen_splits_it():
    Ma, Cn, L, w0, w1 = aerodynamic_parts()
    for V in (0.0, 12.0, 30.0):
        Ma2, Ca, Ka = aerodynamic_matrices(V)
        np.testing.assert_allclose(Ca, V * (Cn + np.outer(L, w1)), atol=1e-15)
        np.testing.assert_allclose(Ka, V ** 2 * np.outer(L, w0), atol=1e-15)
        assert np.array_equal(Ma, Ma2)
    # with C = 1 the frequency-domain matrix is M s^2 + C s + K of Eq. (4)
    s = np.array([25j, -3 + 20j])
    M, C, K = system_matrices(30.0)
    np.testing.assert_allclose(dynamic_matrix(s, 30.0), M * s[:, None, None] ** 2 + C * s[:, None, None] + K,
                               rtol=1e-14, atol=1e-12)


def test_jones_model_without_lags_is_the_paper_model_exactly():
    for V in (0.0, 30.0, np.linspace(5, 60, 4)):
        A, B = state_space(V)
        A6, B6 = model._jones(V, None, lags=())
        assert np.array_equal(A6, A) and np.array_equal(B6, B)
    A, B = state_space(30.0, aero="jones")
    assert A.shape == (6, 6) and np.all(B[4:] == 0)
    # its oscillatory eigenvalues are roots of its frequency-domain matrix
    lam = np.linalg.eigvals(A)
    for z in lam[lam.imag > 0]:
        sv = np.linalg.svd(dynamic_matrix(z, 30.0, aero="jones"), compute_uv=False)
        assert sv[-1] < 1e-10 * sv[0]


def test_flutter_of_every_model_and_the_frequency_domain_method():
    for aero in ("quasi-steady", "jones"):  # harmonic motion gives the eigenvalue answer
        V, w = model._flutter_frequency_domain(None, 200.0, aero)
        V0, w0 = flutter_speed(aero=aero)
        assert V == pytest.approx(V0, rel=1e-10) and w == pytest.approx(w0, rel=1e-10)
    V_f, w_f = flutter_speed(aero="theodorsen")
    # an independent solution: Newton on Re, Im det D(j omega, V) = 0 from Jones' flutter point
    def F(x):
        d = np.linalg.det(dynamic_matrix(1j * x[1], x[0], aero="theodorsen"))
        return np.array([d.real, d.imag])

    x = np.array(flutter_speed(aero="jones"))
    for _ in range(30):
        J = np.column_stack([(F(x + h) - F(x - h)) / (2 * 1e-6) for h in np.eye(2) * 1e-6])
        x = x - np.linalg.solve(J, F(x))
    assert V_f == pytest.approx(x[0], rel=1e-8) and w_f == pytest.approx(x[1], rel=1e-8)
    assert round(V_f, 2) == 23.50 and round(w_f, 2) == 21.00
    # the exact model's roots cross the axis there
    r = unsteady_roots(np.array([V_f - 0.05, V_f + 0.05]))
    assert r[0, 0].real < 0 < r[1, 0].real


def _textbook_flutter(mu, a, x_alpha, r2, sigma):
    """Flutter from the classical nondimensional determinant (Theodorsen's L_h, L_alpha, M_h,
    M_alpha), quadratic in X = (omega_alpha / omega)^2: a formulation independent of the
    companion's matrices. Returns U / (b omega_alpha) and omega / omega_alpha."""
    def roots(k):
        H1, H0 = scipy.special.hankel2(1, k), scipy.special.hankel2(0, k)
        c = H1 / (H1 + 1j * H0)
        Lh, La, Mh, Mal = 1 - 2j * c / k, 0.5 - 1j * (1 + 2 * c) / k - 2 * c / k ** 2, 0.5, 3 / 8 - 1j / k
        e = 0.5 + a
        p11 = [-mu * sigma ** 2, mu + Lh]
        p22 = [-mu * r2, mu * r2 + Mal - e * (La + Mh) + e ** 2 * Lh]
        poly = np.polymul(p11, p22)
        poly[-1] -= (mu * x_alpha + La - e * Lh) * (mu * x_alpha + Mh - e * Lh)
        return np.roots(poly)

    ks = np.geomspace(0.02, 3.0, 2000)
    best = None
    for k0, k1 in zip(ks[:-1], ks[1:]):
        for x0 in roots(k0):
            x1 = roots(k1)[np.argmin(abs(roots(k1) - x0))]
            if np.sign(x0.imag) != np.sign(x1.imag) and x1.real > 0:
                kf = brentq(lambda kk, ref=x1: roots(kk)[np.argmin(abs(roots(kk) - ref))].imag, k0, k1, xtol=1e-14)
                X = roots(kf)[np.argmin(abs(roots(kf) - x1))].real
                U = 1 / (kf * math.sqrt(X))
                if best is None or U < best[0]:
                    best = (U, 1 / math.sqrt(X))
    return best


@pytest.mark.parametrize("case", [(20.0, -0.2, 0.1, 6 / 25, 0.4), (4.0, -0.4, 0.2, 0.25, 0.25)])
def test_exact_flutter_agrees_with_the_textbook_determinant(case):
    V, w = flutter_speed(AirfoilParameters.typical_section(*case), aero="theodorsen", v_max=50.0)
    U, W = _textbook_flutter(*case)
    assert V == pytest.approx(U, rel=1e-9) and w == pytest.approx(W, rel=1e-9)


def test_controlled_delay_margin_on_every_model():
    for V in (25.0, 30.0, 45.0, 60.0):
        d = design_lqr(V)
        exact = delay_margin_exact(*d.system)
        qs = controlled_delay_margin(V, d.G)
        assert qs.tau_c == pytest.approx(exact.tau_c, rel=1e-10) and qs.method == "pencil"
        # the frequency-domain sweep, run on the models that also have a pencil
        for aero in ("quasi-steady", "jones"):
            sweep = unsteady._frequency_domain_margin(V, d.G, None, aero)
            pencil = controlled_delay_margin(V, d.G, aero=aero)
            assert sweep.tau_c == pytest.approx(pencil.tau_c, rel=1e-10)
            assert sweep.omega_c == pytest.approx(pencil.omega_c, rel=1e-10)
    th = controlled_delay_margin(30.0, design_lqr(30.0).G, aero="theodorsen")
    assert th.method == "theodorsen sweep" and round(th.tau_c, 4) == 0.0309
    # independent check: j omega_c is a root of the delayed characteristic matrix
    G = design_lqr(30.0).G
    D, E = unsteady._loop_matrices(np.array([th.omega_c]), 30.0, G, None, "theodorsen")
    sv = np.linalg.svd(D[0] + E[0] * np.exp(-1j * th.omega_c * th.tau_c), compute_uv=False)
    assert sv[-1] < 1e-10 * sv[0]


def test_delay_free_stability_by_the_argument_principle():
    G = design_lqr(30.0).G
    for aero in ("quasi-steady", "jones", "theodorsen"):
        assert delay_free_stable(30.0, G, aero=aero)
        assert not delay_free_stable(30.0, np.zeros((2, 4)), aero=aero)  # the open loop flutters at 30 m/s
    # with C = 1 it agrees with the eigenvalues of A - B G for gains around the LQR one
    rng = np.random.default_rng(3)
    A, B = state_space(30.0)
    for _ in range(10):
        Gr = G * rng.uniform(0.0, 2.0, G.shape)
        stable = np.linalg.eigvals(A - B @ Gr).real.max() < 0
        assert delay_free_stable(30.0, Gr, aero="quasi-steady") == stable
    with pytest.raises(ValueError, match="not stable"):
        controlled_delay_margin(30.0, np.zeros((2, 4)), aero="theodorsen")


def test_time_response_on_the_finite_state_model():
    d = design_lqr(30.0)
    A, B = state_space(30.0, aero="jones")
    full = np.zeros((2, 6))
    full[:, :4] = d.G
    tau_c = controlled_delay_margin(30.0, d.G, aero="jones").tau_c
    for factor, grows in ((0.9, False), (1.1, True)):
        sim = simulate(A, -B @ full, factor * tau_c, 3.0)
        late, early = np.abs(sim.y[-500:, 1]).max(), np.abs(sim.y[:500, 1]).max()
        assert (late > early) == grows


def test_bad_input_names_the_argument():
    G = design_lqr(30.0).G
    with pytest.raises(ValueError, match="aero must be one of"):
        controlled_delay_margin(30.0, G, aero="wagner")
    with pytest.raises(ValueError, match="V must be"):
        controlled_delay_margin(0.0, G, aero="theodorsen")
    with pytest.raises(ValueError, match="G must"):
        controlled_delay_margin(30.0, np.zeros((2, 6)), aero="theodorsen")
    with pytest.raises(ValueError, match="G"):
        controlled_delay_margin(30.0, G + 1j, aero="jones")
    with pytest.raises(ValueError, match="V must be > 0"):
        dynamic_matrix(1j, 0.0, aero="theodorsen")
    with pytest.raises(ValueError, match="aero"):
        flutter_speed(aero="vortex")
    assert JONES == ((0.165, 0.0455), (0.335, 0.3))


def test_the_guided_exact_margin_is_the_dense_sweeps():
    """Issue 24: the exact-C(k) margin guided by Jones' crossings is the dense sweep's, to 1e-12,
    at every speed of Table 4; a guide that points elsewhere sends it back to the dense sweep."""
    gains = [(V, design_lqr(V).G) for V in range(25, 61, 5)]
    guided = [controlled_delay_margin(V, G, aero="theodorsen") for V, G in gains]
    saved = dict(unsteady._GUIDES)
    unsteady._GUIDES.clear()
    try:
        dense = [controlled_delay_margin(V, G, aero="theodorsen") for V, G in gains]
    finally:
        unsteady._GUIDES.update(saved)
    for a, b in zip(guided, dense):
        assert a.tau_c == pytest.approx(b.tau_c, rel=1e-12) and a.omega_c == pytest.approx(b.omega_c, rel=1e-12)


def test_a_misleading_guide_falls_back_to_the_dense_sweep(monkeypatch):
    G = design_lqr(30.0).G
    right = controlled_delay_margin(30.0, G, aero="theodorsen")
    calls = []

    def wrong(A0, A1):
        calls.append(1)
        return np.array([[3.0 * right.omega_c, right.tau_c]])  # one crossing, at the wrong frequency

    monkeypatch.setattr(unsteady, "pencil_crossings", wrong)
    misled = controlled_delay_margin(30.0, G, aero="theodorsen")
    assert calls and misled.tau_c == pytest.approx(right.tau_c, rel=1e-12)
