import math

import numpy as np
import pytest
from airfoil_delay import (
    AirfoilParameters,
    aerodynamic_matrices,
    divergence_speed,
    eigenvalues,
    flutter_speed,
    frequency_crossing,
    mode_branches,
    reference,
    state_space,
    structural_matrices,
    system_matrices,
)

P = AirfoilParameters()
PI_RHO = math.pi * 1.225  # pi rho_a s_p, s_p = 1


def test_aerodynamic_matrices_hand_values():
    """Entries of Eqs. (5)-(7) worked out by hand at V = 10 m/s."""
    b, a, V = 0.135, -0.6847, 10.0
    Ma, Ca, Ka = aerodynamic_matrices(V)
    assert Ma[0, 0] == pytest.approx(PI_RHO * 0.018225)           # pi rho b^2
    assert Ma[0, 1] == pytest.approx(PI_RHO * 0.002460375 * 0.6847)  # -pi rho b^3 a
    assert Ma[1, 1] == pytest.approx(PI_RHO * b ** 4 * (0.125 + 0.46881409))
    assert Ca[0, 0] == pytest.approx(2 * PI_RHO * b * V)
    assert Ca[0, 1] == pytest.approx(PI_RHO * b ** 2 * V * (1 + 2 * 1.1847))
    assert Ca[1, 0] == pytest.approx(-2 * PI_RHO * b ** 2 * V * (0.5 + a))
    assert Ca[1, 1] == pytest.approx(-2 * PI_RHO * b ** 3 * V * a * 1.1847)
    assert Ka[0, 0] == 0 and Ka[1, 0] == 0
    assert Ka[0, 1] == pytest.approx(2 * PI_RHO * b * V ** 2)
    assert Ka[1, 1] == pytest.approx(-2 * PI_RHO * b ** 2 * V ** 2 * (0.5 + a))


def test_symmetry_properties_stated_in_the_paper():
    Ms, Cs, Ks = structural_matrices()
    Ma, Ca, Ka = aerodynamic_matrices(30.0)
    for S in (Ms, Cs, Ks, Ma):
        np.testing.assert_array_equal(S, S.T)
    assert not np.allclose(Ca, Ca.T)
    assert not np.allclose(Ka, Ka.T)


def test_matrices_match_the_independent_expansion_of_the_lift_and_moment():
    for V in (0.0, 12.5, 30.0, 60.0):
        M, C, K = system_matrices(V)
        coeffs = reference.quadratic_coefficients(V)
        np.testing.assert_allclose(M, coeffs[:, :, 0], rtol=1e-13, atol=1e-15)
        np.testing.assert_allclose(C, coeffs[:, :, 1], rtol=1e-13, atol=1e-13)
        np.testing.assert_allclose(K, coeffs[:, :, 2], rtol=1e-13, atol=1e-12)


def test_state_space_structure_and_vectorisation():
    A, B = state_space(30.0)
    np.testing.assert_array_equal(B, np.vstack([np.zeros((2, 2)), np.eye(2)]))
    np.testing.assert_array_equal(A[:2], np.hstack([np.zeros((2, 2)), np.eye(2)]))
    M, C, K = system_matrices(30.0)
    np.testing.assert_allclose(M @ A[2:, :2], -K, atol=1e-9)
    np.testing.assert_allclose(M @ A[2:, 2:], -C, atol=1e-12)
    speeds = np.linspace(0, 60, 7)
    stacked = state_space(speeds)[0]
    assert stacked.shape == (7, 4, 4)
    for V, Ak in zip(speeds, stacked):
        np.testing.assert_allclose(Ak, state_space(V)[0], rtol=1e-14)


def test_eigenvalues_at_rest():
    lam = eigenvalues(0.0)
    up = np.sort_complex(lam[lam.imag > 0])
    # Sec. 2: 10.94 and 37.70 rad/s, real parts about -0.318 and -7.066
    assert up[1].imag == pytest.approx(10.94, abs=0.005)
    assert up[0].imag == pytest.approx(37.70, abs=0.005)
    assert up[1].real == pytest.approx(-0.318, abs=5e-4)
    assert up[0].real == pytest.approx(-7.066, abs=5e-4)
    np.testing.assert_allclose(np.sort_complex(lam), np.sort_complex(reference.eigenvalues_quartic(0.0)),
                               rtol=1e-10)


def test_flutter_speed_is_a_root_not_a_grid_point():
    V_f, omega_f = flutter_speed()
    assert round(V_f, 2) == 23.46 and round(omega_f, 2) == 24.32
    for V, sign in ((V_f - 1e-6, -1), (V_f + 1e-6, 1)):
        lam = eigenvalues(V)
        assert np.sign(lam.real.max()) == sign
    lam = eigenvalues(V_f)
    assert abs(lam.real.max()) < 1e-9
    # the crossing eigenvalue belongs to mode I (the one at 10.94 rad/s at V = 0)
    br = mode_branches(np.linspace(0, V_f, 500))
    assert br.lambda_I[-1].imag == pytest.approx(omega_f, rel=1e-8)


def test_flutter_speed_errors():
    with pytest.raises(ValueError, match="v_max"):
        flutter_speed(v_max=10.0)
    with pytest.raises(ValueError, match="v_max must be > 0"):
        flutter_speed(v_max=-1.0)


def test_divergence_speed():
    assert divergence_speed() == math.inf  # 1/2 + a_bar < 0 for Table 1
    p = AirfoilParameters(a_bar=0.2)
    V_d = divergence_speed(p)
    # det K = k_h (k_alpha - 2 pi rho b^2 s_p V^2 (1/2 + a)) = 0
    assert V_d == pytest.approx(math.sqrt(6.833 / (2 * PI_RHO * 0.135 ** 2 * 0.7)), rel=1e-12)
    assert abs(np.linalg.det(system_matrices(V_d, p)[2])) < 1e-8


def test_frequency_crossing():
    V, omega = frequency_crossing()
    assert (round(V, 2), round(omega, 2)) == (25.93, 25.65)
    br = mode_branches(np.array([V - 0.01, V + 0.01]))
    gap = br.lambda_I.imag - br.lambda_II.imag
    assert gap[0] * gap[1] < 0
    with pytest.raises(ValueError, match="do not cross"):
        frequency_crossing(v_min=30.0, v_max=40.0)


def test_mode_branches_follow_modes_not_indices():
    br = mode_branches(np.linspace(0, 60, 241))
    assert br.lambda_I[0].imag == pytest.approx(10.94, abs=0.005)
    # Mode I flutters: its real part is the positive one above V_f; mode II stays stable.
    above = br.V > 24
    assert np.all(br.lambda_I.real[above] > 0) and np.all(br.lambda_II.real < 0)
    # Continuous branches: no jump larger than a few grid steps of movement.
    assert np.max(np.abs(np.diff(br.lambda_I))) < 1.0


def test_bad_speeds():
    with pytest.raises(ValueError, match="V .*>= 0"):
        state_space(-1.0)
    with pytest.raises(ValueError, match="finite"):
        eigenvalues(np.array([1.0, np.nan]))
    with pytest.raises(ValueError, match="increasing"):
        mode_branches([3.0, 2.0, 1.0])
    with pytest.raises(ValueError, match="oscillatory"):
        mode_branches(np.linspace(60, 80, 50))
    with pytest.raises(ValueError, match="params"):
        state_space(1.0, params={"m": 2})
