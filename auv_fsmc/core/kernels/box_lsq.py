"""Bounded least squares, min |A x - b|^2 with lo <= x <= hi, by a primal active-set method: the allocation's
saturated case (kernels/actuation.py's allocate), a handful of actuators.

The method (Stark & Parker 1995's BVLS, the same one scipy's `lsq_linear(method="bvls")` runs; Nocedal & Wright
2006, algorithm 16.3): keep a feasible x and the set F of variables not held at a bound. Solve the least squares
on F with the others fixed; if that point is feasible take it and check the held variables' multipliers, the
gradient g = A^T (A x - b): a variable at its lower bound is right when g_i >= 0, at its upper one when
g_i <= 0. Free the most wrong one and repeat; if none is wrong, x is optimal (the KKT conditions of a convex
problem). If the point is not feasible, move towards it as far as the bounds allow and hold the variable that
stopped the move. Each subproblem is solved by Householder QR with column pivoting (`lstsq_columns`): a
rank-deficient A (a direction no actuator makes) is answered with a basic solution, the columns beyond its
numerical rank held at zero. The allocation's A always has full column rank (its rows of the thrust's weight).

Written here rather than called from scipy: scipy.optimize costs about a second to import (it stalled a
real-time thruster_allocator) and each call some 300 us of Python around a few 6 x 3 solves; and as a kernel
(kernels/jit.py) it is compiled with the allocation and the mission loop. Small loops, not numpy calls: on
ten rows and four columns a numpy call costs more than its arithmetic. Tested against scipy's `lsq_linear` on
random problems (test/test_box_lsq.py).
"""
import math

import numpy as np

from .jit import kernel


@kernel
def lstsq_columns(A, cols, nc, r):
    """z (nc,) minimising |sum_q A[:, cols[q]] z_q - r| over the first nc columns listed in cols: Householder QR
    with column pivoting (Golub & Van Loan, algorithm 5.4.1), the columns beyond the numerical rank (a pivot below
    1e-13 of the first times the size) held at zero."""
    n = A.shape[0]
    R = np.empty((n, nc))
    for q in range(nc):
        for i in range(n):
            R[i, q] = A[i, cols[q]]
    y = r.copy()
    perm = np.arange(nc)
    rank = 0
    first = 0.0
    for j in range(min(n, nc)):
        p, best = j, -1.0            # the remaining column of the largest norm below row j
        for c in range(j, nc):
            s = 0.0
            for i in range(j, n):
                s += R[i, c] * R[i, c]
            if s > best:
                p, best = c, s
        if p != j:
            for i in range(n):
                R[i, j], R[i, p] = R[i, p], R[i, j]
            perm[j], perm[p] = perm[p], perm[j]
        norm = math.sqrt(best)
        if j == 0:
            first = norm
        if norm == 0.0 or norm <= 1e-13 * first * max(n, nc):
            break
        alpha = -norm if R[j, j] >= 0.0 else norm      # the reflection H x = alpha e_1, without cancellation
        v0 = R[j, j] - alpha
        vv = v0 * v0 + (best - R[j, j] * R[j, j])      # |v|^2, v = x - alpha e_1
        if vv > 0.0:
            for c in range(j + 1, nc):
                s = v0 * R[j, c]
                for i in range(j + 1, n):
                    s += R[i, j] * R[i, c]
                s = 2.0 * s / vv
                R[j, c] -= s * v0
                for i in range(j + 1, n):
                    R[i, c] -= s * R[i, j]
            s = v0 * y[j]
            for i in range(j + 1, n):
                s += R[i, j] * y[i]
            s = 2.0 * s / vv
            y[j] -= s * v0
            for i in range(j + 1, n):
                y[i] -= s * R[i, j]
        R[j, j] = alpha
        rank = j + 1
    zp = np.zeros(nc)
    for j in range(rank - 1, -1, -1):    # R[:rank, :rank] zp = (Q^T r)[:rank]
        s = y[j]
        for c in range(j + 1, rank):
            s -= R[j, c] * zp[c]
        zp[j] = s / R[j, j]
    z = np.zeros(nc)
    for q in range(nc):
        z[perm[q]] = zp[q]
    return z


@kernel
def box_lsq(A, b, lo, hi, x0, max_iter):
    """(x (m,), iterations) minimising |A x - b| within lo <= x <= hi (A: (n, m); lo < hi elementwise), from the
    start x0 clipped into the box (the allocation passes its unbounded solution), in at most max_iter iterations
    (0: 10 m + 10)."""
    n, m = A.shape
    x = np.empty(m)
    free = np.empty(m, dtype=np.bool_)
    amax, bmax, xmax = 0.0, 0.0, 0.0
    for j in range(m):
        x[j] = min(max(x0[j], lo[j]), hi[j])
        free[j] = lo[j] < x[j] < hi[j]
        xmax = max(xmax, abs(x[j]))
        for i in range(n):
            amax = max(amax, abs(A[i, j]))
    for i in range(n):
        bmax = max(bmax, abs(b[i]))
    tol = 1e-12 * max(amax * (bmax + amax * xmax), 1e-300)     # a multiplier this small is zero
    cols = np.empty(m, dtype=np.int64)
    r = np.empty(n)
    iterations = 0
    for it in range(1, (max_iter if max_iter > 0 else 10 * m + 10) + 1):
        iterations = it
        nf = 0
        for j in range(m):
            if free[j]:
                cols[nf] = j
                nf += 1
        if nf > 0:
            for i in range(n):                        # the right-hand side with the held variables moved over
                s = b[i]
                for j in range(m):
                    if not free[j]:
                        s -= A[i, j] * x[j]
                r[i] = s
            z = lstsq_columns(A, cols, nf, r)
            alpha, out = 1.0, False
            for q in range(nf):
                j = cols[q]
                if z[q] < lo[j] or z[q] > hi[j]:
                    out = True
                    room = ((lo[j] if z[q] < lo[j] else hi[j]) - x[j]) / (z[q] - x[j])
                    alpha = min(alpha, min(max(room, 0.0), 1.0))
            if out:                                   # move towards z as far as the box allows
                for q in range(nf):
                    j = cols[q]
                    xn = x[j] + alpha * (z[q] - x[j])
                    if z[q] < lo[j] or z[q] > hi[j]:
                        room = ((lo[j] if z[q] < lo[j] else hi[j]) - x[j]) / (z[q] - x[j])
                        if room <= alpha:             # a variable the move stopped at: held at its bound
                            xn = lo[j] if z[q] < lo[j] else hi[j]
                            free[j] = False
                    x[j] = min(max(xn, lo[j]), hi[j])
                continue
            for q in range(nf):
                x[cols[q]] = z[q]
        for i in range(n):                            # the residual A x - b
            s = -b[i]
            for j in range(m):
                s += A[i, j] * x[j]
            r[i] = s
        worst, wi = 0.0, -1                           # the held variable whose multiplier is most wrong
        for j in range(m):
            if not free[j]:
                g = 0.0
                for i in range(n):
                    g += A[i, j] * r[i]
                wrong = -g if x[j] <= lo[j] else (g if x[j] >= hi[j] else 0.0)
                if wi < 0 or wrong > worst:
                    worst, wi = wrong, j
        if wi < 0 or worst <= tol:
            return x, iterations
        free[wi] = True
    return x, iterations
