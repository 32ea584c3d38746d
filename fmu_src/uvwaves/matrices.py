"""The inverse of the 6 x 6 mass matrix, one algorithm for Python and the kernel.

The reference model (:class:`uvwaves.dynamics.VehicleModel`) and the
compiled initialization (:mod:`uvwaves.kernel.vehicle`) both invert the mass
matrix by :func:`invert`, so the plant FMU built without Python has the
inverse the Python one has, to the last bit (LAPACK's ``numpy.linalg.inv``
would differ from any loop of ours in the last bits).
"""

import numpy as np

from . import jit

__all__ = ["invert", "inverse", "SINGULAR"]

#: Why a mass matrix has no inverse (also the plant FMU's message: kernel.abi).
SINGULAR = "the vehicle's mass matrix (rigid body plus added mass) is singular"


@jit.jitable
def invert(matrix, inverse, work):
    """``inverse`` = the inverse of the 6 x 6 row-major ``matrix`` (flat, 36)
    by Gauss-Jordan elimination with partial pivoting; ``work`` (72) is
    scratch. Returns False for a singular matrix."""
    for i in range(6):
        for j in range(6):
            work[12 * i + j] = matrix[6 * i + j]
            work[12 * i + 6 + j] = 1.0 if i == j else 0.0
    for column in range(6):
        pivot = column
        for row in range(column + 1, 6):
            if abs(work[12 * row + column]) > abs(work[12 * pivot + column]):
                pivot = row
        if work[12 * pivot + column] == 0.0:
            return False
        if pivot != column:
            for j in range(12):
                work[12 * pivot + j], work[12 * column + j] = (work[12 * column + j],
                                                               work[12 * pivot + j])
        scale = 1.0 / work[12 * column + column]
        for j in range(12):
            work[12 * column + j] *= scale
        for row in range(6):
            if row != column:
                factor = work[12 * row + column]
                if factor != 0.0:
                    for j in range(12):
                        work[12 * row + j] -= factor * work[12 * column + j]
    for i in range(6):
        for j in range(6):
            inverse[6 * i + j] = work[12 * i + 6 + j]
    return True


def inverse(matrix):
    """The inverse of a 6 x 6 ``matrix`` by :func:`invert`; ValueError when it is singular."""
    result = np.zeros(36)
    if not invert(np.ascontiguousarray(matrix, dtype=float).ravel(), result, np.zeros(72)):
        raise ValueError(SINGULAR)
    return result.reshape(6, 6)
