"""Angle helpers."""
import math

import numpy as np

TWO_PI = 2.0 * math.pi


def wrap_pi(a):
    """Wrap an angle (float or array) to [-pi, pi)."""
    if isinstance(a, float):
        return (a + math.pi) % TWO_PI - math.pi
    return (np.asarray(a) + np.pi) % TWO_PI - np.pi
