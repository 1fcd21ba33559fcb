"""Sparse factorization of Hessians, shared by the Newton polish and linear response.

A symmetric stiffness (every frictionless model) is factorized by SuperLU in symmetric mode
with a symmetric ordering (MMD on A^T + A, diagonal pivots), about three times cheaper than the
general LU.  A model whose stiffness is not symmetric (sliding friction, ``ParticleModel.symmetric
= False``) takes the general path: column ordering COLAMD with threshold partial pivoting, the
same call with SuperLU's defaults.  Either way the factorization is computed once and reused
for every right-hand side.
"""
from __future__ import annotations

import warnings

import scipy.sparse.linalg as spla


class SingularMatrixError(RuntimeError):
    """The matrix could not be factorized (exactly singular to SuperLU's pivoting).

    Args: the SuperLU message.
    """


def factorize(A, symmetric: bool = True):
    """SuperLU factorization of the sparse square matrix ``A``; returns the object with ``solve``.

    Args:
        A: scipy sparse matrix (n, n).
        symmetric: True for a symmetric matrix (symmetric mode and ordering), False for the
            general path (COLAMD, partial pivoting).
    Raises SingularMatrixError when SuperLU finds the matrix singular.
    """
    A = A.tocsc()
    with warnings.catch_warnings():
        warnings.simplefilter("error", spla.MatrixRankWarning)
        try:
            if symmetric:
                return spla.splu(A, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                                 options=dict(SymmetricMode=True))
            return spla.splu(A, permc_spec="COLAMD")
        except (spla.MatrixRankWarning, RuntimeError) as err:
            raise SingularMatrixError(str(err)) from None
