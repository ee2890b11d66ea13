"""Small linear-algebra pieces shared by the Newton refinements of Eq. (24)."""
import numpy as np

__all__ = ["det_and_derivatives"]


def det_and_derivatives(M, dMs):
    """``det M`` and its derivatives along each ``dM`` of ``dMs`` (Jacobi's formula).

    ``d det M = sum_j det(M with column j replaced by column j of dM)``: the
    column form, exact also where ``M`` is singular (at the root being polished),
    the n replacements of every derivative computed as one batched determinant.
    """
    M = np.asarray(M)
    n = M.shape[0]
    dMs = np.asarray(dMs)  # (d, n, n)
    stack = np.broadcast_to(M, (dMs.shape[0], n, n, n)).copy()  # [d, j] = M, column j from dM_d
    j = np.arange(n)
    stack[:, j, :, j] = np.moveaxis(dMs, 2, 0)[j]
    return np.linalg.det(M), np.linalg.det(stack).sum(axis=1)
