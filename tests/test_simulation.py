"""Time integration of the delayed system and measurement of its response (Figs. 4, 11)."""
import numpy as np
import pytest
from airfoil_delay import DelaySystem, design_lqr, join_gain, state_space
from airfoil_delay.delay import delay_margin_exact
from airfoil_delay.paper.published import load_table
from airfoil_delay.paper.studies import response_data
from airfoil_delay.simulation import default_y0, measure_oscillation, simulate
from airfoil_delay.spectrum import dde_roots
from scipy.linalg import expm


def test_exact_solution_of_the_method_of_steps():
    # x' = -x(t - 1), x = 1 for t <= 0: x(3) = 1 - 3 + 2 - 1/6 = -1/6
    s = simulate([[0.0]], [[-1.0]], 1.0, 3.0, y0=[1.0], history=[1.0], dt=0.25)
    assert abs(s.y[-1, 0] + 1 / 6) < 1e-12
    # x(t) = 1 - t on [0, 1], 1 - t + (t - 1)^2 / 2 on [1, 2]
    np.testing.assert_allclose(s.y[s.t <= 1, 0], 1 - s.t[s.t <= 1], atol=1e-13)
    t = s.t[(s.t >= 1) & (s.t <= 2)]
    np.testing.assert_allclose(s.y[(s.t >= 1) & (s.t <= 2), 0], 1 - t + (t - 1) ** 2 / 2, atol=1e-13)


def test_history_function():
    s = simulate([[0.0]], [[-1.0]], 1.0, 1.0, y0=[1.0], history=lambda t: np.array([1.0 + t]), dt=0.5)
    # x' = -(1 + t - 1) = -t on [0, 1]: x(1) = 1 - 1/2
    assert s.y[-1, 0] == pytest.approx(0.5, abs=1e-12)


def test_zero_delay_is_the_controlled_ode():
    A0, A1 = design_lqr(30.0).system
    s = simulate(A0, A1, 0.0, 0.5, dt=0.05)
    np.testing.assert_allclose(s.y[-1], expm((A0 + A1) * 0.5) @ default_y0(4), atol=1e-15)


def test_error_against_a_run_at_ten_times_finer_tolerance():
    A0, A1 = design_lqr(30.0).system
    tau = 0.99 * delay_margin_exact(A0, A1)[0]
    coarse = simulate(A0, A1, tau, 2.0)
    fine = simulate(A0, A1, tau, 2.0, rtol=1e-11, atol=1e-15)
    error = np.abs(coarse.y - fine.y).max() / np.abs(fine.y).max()
    assert error < 1e-8, f"relative integrator error {error:.1e}"


@pytest.mark.parametrize("system", ["lqr", "30+", "30-"])
def test_measured_response_matches_the_rightmost_root(system):
    if system == "lqr":
        A0, A1 = design_lqr(30.0).system
    else:
        row = {r["case"]: r for r in load_table("table8")["rows"]}[system]
        A0, A1 = DelaySystem.closed_loop(*state_space(30.0), join_gain(row["f"], row["g"]))
    data = response_data(A0, A1, chi=0.01, t_end=2.0, order=6)
    for meas, root in ((data.measured_below, data.root_below), (data.measured_above, data.root_above)):
        assert abs(meas.omega - root.imag) / root.imag < 5e-3
        assert np.sign(meas.sigma) == np.sign(root.real)
        assert abs(meas.sigma - root.real) / abs(root.real) < 5e-2
    assert data.measured_below.sigma < 0 < data.measured_above.sigma


def test_measure_oscillation_on_a_known_signal():
    t = np.linspace(0, 3, 6001)
    o = measure_oscillation(t, np.exp(-0.7 * t) * np.cos(12.0 * t + 0.3))
    assert o.omega == pytest.approx(12.0, rel=1e-4) and o.sigma == pytest.approx(-0.7, rel=1e-3)
    with pytest.raises(ValueError, match="fewer than 4 extrema"):
        measure_oscillation(t, t)


def test_simulate_bad_input():
    A0, A1 = design_lqr(30.0).system
    with pytest.raises(ValueError, match="tau must be >= 0"):
        simulate(A0, A1, -0.01, 1.0)
    with pytest.raises(ValueError, match="t_end must be > 0"):
        simulate(A0, A1, 0.01, 0.0)
    with pytest.raises(ValueError, match="y0 must have 4 entries"):
        simulate(A0, A1, 0.01, 1.0, y0=[1.0, 0.0])
    with pytest.raises(ValueError, match="finite"):
        simulate(A0, A1, 0.01, 1.0, y0=[np.nan, 0, 0, 0])
    with pytest.raises(ValueError, match="dt must be > 0"):
        simulate(A0, A1, 0.01, 1.0, dt=-1.0)
    with pytest.raises(ValueError, match="history must have 4 entries"):
        simulate(A0, A1, 0.01, 1.0, history=[0.0])


def test_rightmost_root_sign_brackets_tau_c():
    A0, A1 = design_lqr(30.0).system
    tau = delay_margin_exact(A0, A1)[0]
    assert dde_roots(A0, A1, 0.99 * tau)[0].real < 0 < dde_roots(A0, A1, 1.01 * tau)[0].real


def test_control_effort_is_the_delayed_feedback():
    """u(t) = -G y(t - tau) from the dense output: it matches the sampled response read at
    t - tau (interpolated on a fine grid), and is zero before tau (zero history)."""
    d = design_lqr(30.0)
    tau = 0.5 * delay_margin_exact(*d.system).tau_c
    s = simulate(*d.system, tau, 0.2, G=d.G, dt=0.0001)
    assert s.u.shape == (s.t.size, 2)
    later, before = s.t > tau * (1 + 1e-9), s.t < tau * (1 - 1e-9)
    lagged = np.array([np.interp(s.t[later] - tau, s.t, s.y[:, j]) for j in range(4)]).T
    np.testing.assert_allclose(s.u[later], -lagged @ d.G.T, rtol=1e-4, atol=1e-6 * np.abs(s.u).max())
    np.testing.assert_allclose(s.u[before], 0.0)
    for method in ("exact", "dop853"):  # at t = tau the delayed state is y(0)
        # tau = 2^-6 s and dt = tau / 8 are binary fractions: the grid holds t = tau exactly
        r = simulate(*d.system, 2.0**-6, 0.2, G=d.G, dt=2.0**-9, method=method)
        assert r.t[8] == 2.0**-6
        np.testing.assert_allclose(r.u[8], -d.G @ r.y[0], rtol=1e-9)
    with pytest.raises(ValueError, match="G must have 4 columns"):
        simulate(*d.system, tau, 0.2, G=np.ones((2, 3)))


def test_dde_roots_order_positive_frequency_first():
    A0, A1 = design_lqr(30.0).system
    for tau in (0.0, 0.01, 0.03):
        r = dde_roots(A0, A1, tau, n_roots=4)
        assert np.all(np.diff(r.real) <= 1e-9 * np.abs(r).max())
        assert r[0].imag > 0 and r[1] == pytest.approx(np.conj(r[0]), rel=1e-8)


def test_exact_method_is_exact_and_agrees_with_dop853():
    """x' = -x(t - 1) with x = 1 before 0 is a piecewise polynomial: x(3) = -1/6, x(2.5) =
    -19/48; on the airfoil the exact method and DOP853 at tight tolerance agree to 1e-9."""
    s = simulate([[0.0]], [[-1.0]], 1.0, 3.0, y0=[1.0], history=[1.0], dt=0.01)
    assert s.method == "exact" and abs(s.y[-1, 0] + 1 / 6) < 1e-14 and abs(s.y[250, 0] + 19 / 48) < 1e-14
    d = design_lqr(30.0)
    tau = 1.01 * delay_margin_exact(*d.system).tau_c
    exact = simulate(*d.system, tau, 2.0)
    step = exact.t[1] - exact.t[0]
    assert step <= 2.0 / 4000 and abs(tau / step - round(tau / step)) < 1e-9  # aligned with tau
    ref = simulate(*d.system, tau, 2.0, dt=step, rtol=1e-12, atol=1e-16, method="dop853")
    k = min(len(ref.t), len(exact.t))
    np.testing.assert_allclose(exact.y[:k], ref.y[:k], atol=1e-9 * np.abs(ref.y).max())
    short = simulate(*d.system, 0.0005, 0.5, dt=0.01, G=d.G)  # a delay below the output step
    fine = simulate(*d.system, 0.0005, 0.5, dt=0.0005, G=d.G)
    np.testing.assert_allclose(short.u, fine.u[::20], rtol=1e-12, atol=1e-18)
    with pytest.raises(ValueError, match="history function"):
        simulate(*d.system, tau, 0.1, history=lambda t: np.zeros(4), method="exact")
