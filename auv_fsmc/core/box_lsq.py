"""Bounded least squares, min |A x - b|^2 with lo <= x <= hi, by a primal active-set method: the allocation's
saturated case (core/thrusters.py), a handful of actuators.

The method (Stark & Parker 1995's BVLS, the same one scipy's `lsq_linear(method="bvls")` runs; Nocedal & Wright
2006, algorithm 16.3): keep a feasible x and the set F of variables not held at a bound. Solve the least squares
on F with the others fixed; if that point is feasible take it and check the held variables' multipliers, the
gradient g = A^T (A x - b): a variable at its lower bound is right when g_i >= 0, at its upper one when
g_i <= 0. Free the most wrong one and repeat; if none is wrong, x is optimal (the KKT conditions of a convex
problem). If the point is not feasible, move towards it as far as the bounds allow and hold the variable that
stopped the move. Each subproblem is solved by numpy's least squares (SVD): a rank-deficient A (a direction no
actuator makes) is answered with its least-norm solution, as the pseudo-inverse does.

Written here rather than called from scipy: scipy.optimize costs about a second to import (it stalled a
real-time thruster_allocator) and each call some 300 us of Python around a few 6 x 3 solves. Tested against
scipy's `lsq_linear` on random problems (test/test_box_lsq.py).
"""
import numpy as np


def box_lsq(A, b, lo, hi, x0=None, max_iter=None):
    """x (m,) minimising |A x - b| within lo <= x <= hi (A: (n, m); lo < hi elementwise); x0: a start (clipped into
    the box; the allocation passes its unbounded solution). Returns (x, iterations)."""
    A, b = np.asarray(A, dtype=float), np.asarray(b, dtype=float)
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    m = A.shape[1]
    x = np.clip(np.zeros(m) if x0 is None else np.asarray(x0, dtype=float), lo, hi)
    free = (x > lo) & (x < hi)
    scale = max(float(np.abs(A).max()) * (float(np.abs(b).max()) + float(np.abs(A).max() * np.abs(x).max())), 1e-300)
    tol = 1e-12 * scale                              # a multiplier this small is zero
    iterations = 0
    for iterations in range(1, (max_iter or 10 * m + 10) + 1):
        if free.any():
            held = ~free
            r = b - A[:, held] @ x[held]
            z = np.linalg.lstsq(A[:, free], r, rcond=None)[0]
            lo_f, hi_f, x_f = lo[free], hi[free], x[free]
            out = (z < lo_f) | (z > hi_f)
            if out.any():                            # move towards z as far as the box allows
                step = z - x_f
                with np.errstate(divide="ignore", invalid="ignore"):
                    room = np.where(z < lo_f, (lo_f - x_f) / step, (hi_f - x_f) / step)
                alpha = float(np.clip(room[out], 0.0, 1.0).min())
                x_new = x_f + alpha * step
                idx = np.flatnonzero(free)
                stop = out & (room <= alpha)             # the variables the move stopped at
                x_new[stop] = np.where(z[stop] < lo_f[stop], lo_f[stop], hi_f[stop])
                x[idx] = np.clip(x_new, lo_f, hi_f)
                free[idx[stop]] = False
                continue
            x[free] = z
        g = A.T @ (A @ x - b)                        # the multipliers of the held variables
        wrong = np.where(~free & (x <= lo), -g, np.where(~free & (x >= hi), g, 0.0))
        i = int(np.argmax(wrong))
        if wrong[i] <= tol:
            return x, iterations
        free[i] = True
    return x, iterations
