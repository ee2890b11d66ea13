"""Follow eigenvalues along a parameter path, independently of solver ordering.

Eigenvalue solvers return roots in no fixed order, so following "eigenvalue k"
by its index jumps between branches. Here each step is matched to the previous
one by a minimum-cost assignment (Hungarian algorithm) on a linearly
extrapolated prediction.
"""
import numpy as np
from scipy.optimize import linear_sum_assignment

__all__ = ["track_eigenvalues", "match_to"]


def match_to(reference, candidates):
    """Reorder ``candidates`` so that entry k is the one nearest ``reference[k]``.

    Parameters
    ----------
    reference : (n,) complex array
    candidates : (m,) complex array, m >= n

    Returns
    -------
    (n,) complex array
        The matched candidates, as a one-to-one assignment minimising the total
        distance.
    """
    reference = np.atleast_1d(np.asarray(reference))
    candidates = np.atleast_1d(np.asarray(candidates))
    if reference.ndim != 1 or candidates.ndim != 1 or candidates.size < reference.size:
        raise ValueError(f"match_to needs 1-D arrays with at least as many candidates as references, "
                         f"got shapes {reference.shape} and {candidates.shape}")
    cost = np.abs(reference[:, None] - candidates[None, :])
    rows, cols = linear_sum_assignment(cost)
    out = np.empty(reference.shape, dtype=complex)
    out[rows] = candidates[cols]
    return out


def track_eigenvalues(eigs):
    """Reorder eigenvalues step by step so that each column is a continuous branch.

    Parameters
    ----------
    eigs : (N, n) complex array
        Eigenvalues at N successive values of a parameter, in any order per row.
        The path must be sampled finely enough that branches move less between
        two steps than they are apart.

    Returns
    -------
    (N, n) complex array
        Same eigenvalues; column k follows the branch that starts at ``eigs[0, k]``.

    Examples
    --------
    >>> e = np.array([[1, 2], [2.1, 1.1], [1.2, 2.2]])
    >>> track_eigenvalues(e).real.tolist()
    [[1.0, 2.0], [1.1, 2.1], [1.2, 2.2]]
    """
    eigs = np.asarray(eigs, dtype=complex)
    if eigs.ndim != 2:
        raise ValueError(f"eigs must be a 2-D array (steps x eigenvalues), got shape {eigs.shape}")
    out = np.empty_like(eigs)
    out[0] = eigs[0]
    for k in range(1, eigs.shape[0]):
        predicted = 2 * out[k - 1] - out[k - 2] if k >= 2 else out[k - 1]
        out[k] = match_to(predicted, eigs[k])
    return out
