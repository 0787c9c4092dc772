"""Float tolerances of the pytest suites, relative to the scale of the signal compared.

Why relative: a float carries about 16 significant digits whatever its size, so a difference
means something only against the magnitude of the values (an absolute 1e-12 on a value of 52 is
160 ulps, on a value of 1e-3 it is 4e9 ulps). Why not at the last digits: the references come
from numpy and Pinocchio wheels whose results depend on the build and the CPU (SIMD dispatch,
pairwise summation, libm), so a comparison must leave room for a few thousand ulps while still
catching any change of the model (which shows as 1e-9 relative or more).

Three levels are used throughout, each stated where it is used:
- `ROUNDING` (1e-11 of the scale, ~45 000 ulps): the same quantity computed by two
  implementations along the same formula (our Rust FMU, the Python/numpy model, Pinocchio).
- `EXACT_PATH` (1e-12 of the scale, ~4 500 ulps): a value our FMU passes through or produces by
  a formula that is exact at that point (a start value held, a boundary of a polynomial at s = 0
  or 1); only our own IEEE-754 arithmetic and libm are involved.
- looser bounds (1e-9 and up) where a numerical method (integration, iteration) sits between the
  two sides; each says why at its use.
"""

import numpy as np

EPS = float(np.finfo(float).eps)
ROUNDING = 1e-11
EXACT_PATH = 1e-12


def scale_of(*signals, floor=0.0):
    """The magnitude a difference is measured against: the largest |value| over the signals
    (a whole column, not one sample, so a zero crossing does not shrink the tolerance), at
    least `floor` (the physical scale of the quantity, e.g. 1 m for positions of an arm)."""
    largest = max((float(np.max(np.abs(np.asarray(s, dtype=float)))) for s in signals), default=0.0)
    return max(largest, floor)


def assert_close(actual, expected, rel, scale=None, floor=0.0, what=""):
    """|actual - expected| <= rel * scale everywhere; scale defaults to `scale_of(expected,
    floor=floor)`. The message gives the worst difference and the bound."""
    actual = np.asarray(actual, dtype=float)
    expected = np.asarray(expected, dtype=float)
    if scale is None:
        scale = scale_of(expected, floor=floor)
    bound = rel * scale
    worst = float(np.max(np.abs(actual - expected))) if actual.size else 0.0
    assert worst <= bound, f"{what}: largest difference {worst:.3g} > {rel:g} x scale {scale:.3g}"
    return worst
