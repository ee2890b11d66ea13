import math

import control
import numpy as np
import pytest
from airfoil_delay import (
    DelaySystem,
    LQR_CASES,
    LQRWeighting,
    associate_poles,
    bryson,
    closed_loop_poles,
    delay_margin_exact,
    design_lqr,
    join_gain,
    lqr_gain,
    paper_poles,
    reference,
    split_gain,
    state_space,
)


def test_bryson_rule():
    np.testing.assert_array_equal(bryson([0.01, 0.1, math.inf]).diagonal(), [1e4, 1e2, 0.0])
    for bad in ([0.0, 1.0], [-1.0], [math.nan], [], [[1.0]]):
        with pytest.raises(ValueError, match="Bryson maxima"):
            bryson(bad)


def test_table7_cases_weights():
    assert LQR_CASES[1].Q.diagonal().tolist() == [1e4, 1e4, 0.0, 0.0]
    assert LQR_CASES[4].Q.diagonal().tolist() == [1e4, 1e4, 1e2, 1e2]
    for w in LQR_CASES.values():
        np.testing.assert_array_equal(w.R, np.eye(2))


@pytest.mark.parametrize("V", [25.0, 30.0, 45.0, 60.0])
@pytest.mark.parametrize("case", [1, 2, 3, 4])
def test_lqr_gain_against_hamiltonian_reference(V, case):
    A, B = state_space(V)
    w = LQR_CASES[case]
    G = lqr_gain(A, B, w.Q, w.R)
    np.testing.assert_allclose(G, reference.lqr_gain_hamiltonian(A, B, w.Q, w.R), rtol=1e-9, atol=1e-9)
    assert np.max(closed_loop_poles(A, B, G).real) < 0


def test_b_equal_identity_would_not_reproduce_table2():
    """The fact behind B = [0; I]: with b = I (B = [0; M^-1]) the printed gains are not found."""
    A, B = state_space(30.0)
    from airfoil_delay import system_matrices
    M = system_matrices(30.0)[0]
    B_identity = np.vstack([np.zeros((2, 2)), np.linalg.inv(M)])
    f, g = split_gain(lqr_gain(A, B_identity, LQR_CASES[1].Q, np.eye(2)))
    assert abs(g[0, 0] - 375.53) > 1.0
    f, g = split_gain(lqr_gain(A, B, LQR_CASES[1].Q, np.eye(2)))
    assert round(g[0, 0], 2) == 375.53


def test_split_and_join_gain():
    G = np.arange(8.0).reshape(2, 4)
    f, g = split_gain(G)
    np.testing.assert_array_equal(f, G[:, 2:].T)
    np.testing.assert_array_equal(g, G[:, :2].T)
    np.testing.assert_array_equal(join_gain(f, g), G)
    with pytest.raises(ValueError, match="q x 2q"):
        split_gain(np.ones((2, 3)))


def test_associate_poles_is_a_bijection_along_a_continuous_path():
    d = design_lqr(30.0)
    open_loop, closed = associate_poles(d.A, d.B, d.G)
    np.testing.assert_allclose(np.sort_complex(open_loop), np.sort_complex(np.linalg.eigvals(d.A)))
    np.testing.assert_allclose(np.sort_complex(closed), np.sort_complex(closed_loop_poles(d.A, d.B, d.G)))
    # Conjugate pairs stay conjugate pairs.
    for k in range(4):
        j = int(np.argmin(np.abs(open_loop - open_loop[k].conj())))
        assert abs(closed[j] - closed[k].conj()) < 1e-8


def test_design_lqr_table2_poles():
    d = design_lqr(30.0)
    np.testing.assert_allclose(d.lambda_uncontrolled.round(2), [4.40 + 27.14j, -20.71 + 24.50j])
    np.testing.assert_allclose(d.lambda_controlled.round(2), [-6.46 + 27.95j, -20.77 + 24.09j])


def test_lqr_bad_input():
    A, B = state_space(30.0)
    Q, R = LQR_CASES[1].Q, np.eye(2)
    with pytest.raises(ValueError, match="B must have 4 rows"):
        lqr_gain(A, B[:3], Q, R)
    with pytest.raises(ValueError, match="Q must be 4x4"):
        lqr_gain(A, B, np.eye(3), R)
    with pytest.raises(ValueError, match="Q must be symmetric positive semi-definite"):
        lqr_gain(A, B, -Q, R)
    with pytest.raises(ValueError, match="R must be symmetric positive definite"):
        lqr_gain(A, B, Q, np.zeros((2, 2)))
    with pytest.raises(ValueError, match="A must be square"):
        lqr_gain(A[:3], B, Q, R)
    with pytest.raises(ValueError, match="finite"):
        lqr_gain(A * np.nan, B, Q, R)
    # Above V_f the unstable mode cannot be reached by an input acting on alpha alone
    # through a zero column: B with only zeros is not stabilisable.
    with pytest.raises(ValueError, match="not stabilisable"):
        lqr_gain(A, np.zeros((4, 2)), Q, R)
    with pytest.raises(ValueError, match="weighting"):
        design_lqr(30.0, weighting=7)
    with pytest.raises(ValueError, match="V must be >= 0"):
        design_lqr(-3.0)


def test_lqr_that_cannot_stabilise_is_refused():
    # Q = 0 at the flutter speed: a mode on the imaginary axis, unobserved by the cost.
    from airfoil_delay import flutter_speed
    A, B = state_space(flutter_speed()[0])
    with pytest.raises(ValueError, match="stabilis"):
        lqr_gain(A, B, np.zeros((4, 4)), np.eye(2))


def test_custom_weighting():
    w = LQRWeighting("soft", (0.1, 0.1, math.inf, math.inf))
    d = design_lqr(30.0, w)
    assert d.weighting is w
    np.testing.assert_allclose(d.G, design_lqr(30.0, 2).G)


def test_design_beyond_the_oscillatory_range_labels_what_it_can():
    """At V >= 69 m/s the pair 3,4 of Table 1's airfoil is two real poles: the design works,
    its tau_c exists (0.01335 s at 70 m/s), the pair 1,2 keeps its label and the rest is said."""
    d = design_lqr(70.0)
    assert d.lambda_uncontrolled[0].imag > 0 and d.lambda_uncontrolled[0].real > 0
    assert np.isnan(d.lambda_uncontrolled[1]) and np.isnan(d.lambda_controlled[1])
    assert len(d.unlabelled) == 2 and all(u.imag == 0 for u, _ in d.unlabelled)
    assert "not oscillatory" in d.note and "V = 70 m/s" in d.note
    assert round(delay_margin_exact(*d.system).tau_c, 5) == 0.01335
    assert design_lqr(30.0).note == "" and not design_lqr(30.0).unlabelled


def test_a_weighting_is_accepted_in_every_form_a_user_writes_it():
    """A case number, a mapping with y_max (as papermill -y gives it), one with Q and R, or a bare Q."""
    Q1 = LQR_CASES[1].Q
    by_maxima = design_lqr(30.0, {"name": "mine", "y_max": [0.01, 0.01, math.inf, math.inf]})
    by_matrix = design_lqr(30.0, {"Q": Q1.tolist(), "R": [[1.0, 0.0], [0.0, 1.0]]})
    bare = design_lqr(30.0, Q1.tolist())
    for d in (by_maxima, by_matrix, bare):
        np.testing.assert_allclose(d.G, design_lqr(30.0, 1).G, rtol=1e-12)
    assert by_maxima.weighting.name == "mine" and hash(by_maxima.weighting)  # hashable: cached
    for bad, why in (({"y_max": [1.0] * 4, "Q": Q1.tolist()}, "not both"), ({"ymax": [1.0] * 4}, "takes y_max"),
                     ({"y_max": [-1.0, 1.0, 1.0, 1.0]}, "y_max"), (7, "Table 7 case"), ({"Q": [[1.0, 2.0]]}, "Q")):
        with pytest.raises(ValueError, match=why):
            design_lqr(30.0, bad)


def test_python_control_views_and_why_control_place_is_not_used():
    """A python-control user goes on with control's tools; control.place (Tits-Yang) finds one
    solution only, in the family V- (tau_c = 0.0090 s), as robust_place's docstring says."""
    d = design_lqr(30.0)
    assert d.plant.state_labels == ["h", "alpha", "h_dot", "alpha_dot"] and d.plant.input_labels == ["u_h", "u_alpha"]
    np.testing.assert_allclose(np.sort_complex(control.poles(d.closed_loop)),
                               np.sort_complex(np.linalg.eigvals(d.A - d.B @ d.G)), rtol=1e-10)
    G_ctrl, _, _ = control.lqr(d.plant, d.Q, d.R)
    np.testing.assert_allclose(G_ctrl, d.G, rtol=1e-10)
    A, B = state_space(30.0)
    m = delay_margin_exact(*DelaySystem.closed_loop(A, B, control.place(A, B, paper_poles(A))))
    assert round(m.tau_c, 4) == 0.0090 and m.omega_c < abs(paper_poles(A)[0].imag)
