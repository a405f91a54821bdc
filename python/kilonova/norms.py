"""Error norms for comparing particle data with exact solutions.

One norm is used throughout kilonova so that numbers quoted by the analysis
tools, the validation tests and the literature can be compared directly.  It
is the convention of splash and Phantom: the mean absolute error normalised by
the largest magnitude of the exact solution, which makes it dimensionless and
independent of the particle count.
"""

import numpy as np


def l1_error(values, exact):
    """Return sum|values - exact| / (N * max|exact|).

    Normalising by max|exact| (rather than point by point) keeps the norm
    finite where the exact solution passes through zero, such as the velocity
    ahead of a shock.  When the exact solution is zero everywhere the norm is
    0 if the values agree exactly and infinite otherwise, which is the limit
    of the formula; NaNs in either input propagate to the result.
    """
    values = np.asarray(values, dtype=float).ravel()
    exact = np.asarray(exact, dtype=float).ravel()
    if values.shape != exact.shape:
        raise ValueError(
            f"l1_error: values and exact differ in size ({values.size} != {exact.size})"
        )
    if values.size == 0:
        raise ValueError("l1_error: no values to compare")

    total_difference = np.sum(np.abs(values - exact))
    scale = values.size * np.max(np.abs(exact))
    if scale == 0.0:
        return 0.0 if total_difference == 0.0 else float("inf")
    return float(total_difference / scale)
