import numpy as np
from airfoil_delay import eigenvalues, track_eigenvalues
from airfoil_delay.tracking import match_to


def test_tracking_is_independent_of_solver_order():
    rng = np.random.default_rng(0)
    speeds = np.linspace(0, 60, 301)
    lam = eigenvalues(speeds)
    shuffled = np.array([row[rng.permutation(4)] for row in lam])
    a = track_eigenvalues(lam)
    b = track_eigenvalues(shuffled)
    # Same branches, whatever the order in each row (up to the order of the first row).
    np.testing.assert_allclose(np.sort_complex(a[0]), np.sort_complex(b[0]))
    for k in range(4):
        j = int(np.argmin(np.abs(b[0] - a[0, k])))
        np.testing.assert_allclose(a[:, k], b[:, j])


def test_crossing_frequencies_are_followed_through_the_crossing():
    # Two branches whose imaginary parts cross while real parts differ.
    t = np.linspace(-1, 1, 41)
    up = -1 + 1j * (10 + t)
    down = 1 + 1j * (10 - t)
    rows = np.stack([np.where(t < 0, up, down), np.where(t < 0, down, up)], axis=1)  # index swap
    tracked = track_eigenvalues(rows)
    np.testing.assert_allclose(tracked[:, 0], up)
    np.testing.assert_allclose(tracked[:, 1], down)


def test_match_to():
    out = match_to(np.array([1 + 1j, 5 + 0j]), np.array([5.1, 9.0, 1.2 + 1j]))
    np.testing.assert_allclose(out, [1.2 + 1j, 5.1])
