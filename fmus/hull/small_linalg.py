"""3 x 3 linear algebra by loops, for the hull's compiled kernels (numba's ``@`` and ``solve`` call
BLAS and LAPACK, whose overhead dwarfs a 3-term sum)."""
from __future__ import annotations

import numpy as np

from fmus.common.jit import kernel

__all__ = ["lu3", "lu3_solve", "solve3v", "solve3m", "dot", "matmul"]


@kernel
def lu3(A):
    """LU factors of a 3 x 3 matrix with partial pivoting: (LU in one array, row permutation)."""
    M = A.copy()
    perm = np.arange(3)
    for col in range(3):
        piv = col
        for i in range(col + 1, 3):
            if abs(M[i, col]) > abs(M[piv, col]):
                piv = i
        if piv != col:
            for j in range(3):
                M[col, j], M[piv, j] = M[piv, j], M[col, j]
            perm[col], perm[piv] = perm[piv], perm[col]
        for i in range(col + 1, 3):
            M[i, col] /= M[col, col]
            for j in range(col + 1, 3):
                M[i, j] -= M[i, col] * M[col, j]
    return M, perm


@kernel
def lu3_solve(M, perm, b, x):
    """x = A^-1 b from the factors of ``lu3``; b and x of shape (3, k)."""
    for c in range(b.shape[1]):
        y0 = b[perm[0], c]
        y1 = b[perm[1], c] - M[1, 0] * y0
        y2 = b[perm[2], c] - M[2, 0] * y0 - M[2, 1] * y1
        x2 = y2 / M[2, 2]
        x1 = (y1 - M[1, 2] * x2) / M[1, 1]
        x[0, c] = (y0 - M[0, 1] * x1 - M[0, 2] * x2) / M[0, 0]
        x[1, c] = x1
        x[2, c] = x2


@kernel
def solve3v(A, b, x):
    """x = A^-1 b, A 3 x 3, b and x of shape (3,)."""
    M, perm = lu3(A)
    out = np.empty((3, 1))
    lu3_solve(M, perm, b.reshape(3, 1), out)
    x[0], x[1], x[2] = out[0, 0], out[1, 0], out[2, 0]


@kernel
def solve3m(A, b, x):
    """x = A^-1 b, A 3 x 3, b and x of shape (3, k)."""
    M, perm = lu3(A)
    lu3_solve(M, perm, b, x)


@kernel
def dot(a, b):
    """a . b for short vectors (numba's ``@`` calls BLAS, whose overhead dwarfs a 3- or 4-term sum)."""
    acc = 0.0
    for i in range(a.size):
        acc += a[i] * b[i]
    return acc


@kernel
def matmul(A, B):
    """A @ B for small matrices (or B a vector), by loops."""
    if B.ndim == 1:
        out = np.zeros(A.shape[0])
        for i in range(A.shape[0]):
            for k in range(A.shape[1]):
                out[i] += A[i, k] * B[k]
        return out
    out2 = np.zeros((A.shape[0], B.shape[1]))
    for i in range(A.shape[0]):
        for k in range(A.shape[1]):
            for j in range(B.shape[1]):
                out2[i, j] += A[i, k] * B[k, j]
    return out2
