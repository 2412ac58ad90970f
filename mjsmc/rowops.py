"""Batch-size independent row products: the one home of the bench's bit-for-bit guarantee.

BLAS (``X @ M.T``) picks its blocking and summation order by the array's shape, so the same row
can round differently in a batch of 1 and a batch of 64. These products are element-wise
multiplications followed by a sum over the last axis, whose rounding depends on the row alone:
a batch member equals its single run bit for bit. Every batched linear map of a plant or a
controller goes through them.
"""

from __future__ import annotations

import numpy as np

_sum = np.add.reduce
"""``np.sum`` without its Python wrapper (the same reduction, so the same bits; these run several
times per control tick on tiny arrays)."""


def rows_times(X: np.ndarray, M: np.ndarray) -> np.ndarray:
    """Row-wise X @ Mᵀ: (N, k), (j, k) -> (N, j) (each row x -> M x)."""
    return _sum(X[:, None, :] * M[None, :, :], -1)


def rows_times_2d(X: np.ndarray, M: np.ndarray) -> np.ndarray:
    """:func:`rows_times` that also takes a single row (k,) as a batch of one."""
    return _sum(np.atleast_2d(X)[:, None, :] * M[None, :, :], -1)


def row_dot(X: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Row-wise X @ v: (N, k), (k,) or (N, k) -> (N,)."""
    return _sum(X * v, -1)


def row_norm(X: np.ndarray) -> np.ndarray:
    """Euclidean norm of each row: (N, k) -> (N,)."""
    return np.sqrt(row_dot(X, X))


def member_times(M: np.ndarray, X: np.ndarray) -> np.ndarray:
    """Row-wise M x for a shared M (a, b) or one M per member (N, a, b): -> (N, a)."""
    if M.ndim == 2:
        return rows_times(X, M)
    return _sum(M * X[:, None, :], -1)
