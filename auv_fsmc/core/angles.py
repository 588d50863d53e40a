"""Angle helpers."""
import math

import numpy as np

TWO_PI = 2.0 * math.pi


def wrap_pi(a):
    """Wrap an angle (float or array) to [-pi, pi) (an array element may land on +pi within
    rounding of the cut)."""
    if isinstance(a, float):
        return (a + math.pi) % TWO_PI - math.pi
    a = np.asarray(a)
    return a - TWO_PI * np.floor((a + np.pi) * (1.0 / TWO_PI))   # as %, 2.5x faster on arrays
