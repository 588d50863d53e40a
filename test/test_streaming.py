"""Bounded memory: metrics fed in blocks equal the whole-run metrics; the row store keeps at
most its cap of evenly spaced steps; a decimated RunLog has the full run's metrics."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_fsmc.core.metrics import MetricsAccumulator, run_metrics
from auv_fsmc.core.nav import NavState
from auv_fsmc.core.runlog import RowStore, RunLog


def _series(seed, n):
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.01, 0.3, n))
    return (t, rng.normal(size=(n, 3)), rng.normal(scale=50, size=(n, 3)), rng.random((n, 3)) > 0.7,
            rng.normal(size=n))


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31), n=st.integers(1, 300), cuts=st.lists(st.integers(1, 299), max_size=8),
       t_tr=st.floats(0.0, 40.0))
def test_metrics_in_blocks_equal_the_metrics_of_the_whole(seed, n, cuts, t_tr):
    t, e, tau, sat, ct = _series(seed, n)
    target = np.cumsum(np.random.default_rng(seed + 1).random(n) < 0.02)     # waypoint switches, settle windows
    whole = run_metrics(t, e, tau, sat, ct, [], True, t_tr, target=target, t_settle=3.0)
    acc = MetricsAccumulator(t_tr, 3.0)
    done = np.arange(n) == n - 1          # a complete run: its last step is the terminal sample
    edges = [0] + sorted({c for c in cuts if c < n}) + [n]
    for a, b in zip(edges[:-1], edges[1:]):
        acc.add(t[a:b], e[a:b], tau[a:b], sat[a:b], ct[a:b], target=target[a:b], done=done[a:b])
    parts = acc.result([], True)
    for dof in ("surge", "heave", "yaw"):
        for k, v in whole[dof].items():
            assert parts[dof][k] == pytest.approx(v, rel=1e-12, abs=1e-12, nan_ok=True), (dof, k)
    assert [(g["waypoint"], g["steps"]) for g in parts["legs"]] == [(g["waypoint"], g["steps"]) for g in whole["legs"]]
    for a, b in zip(parts["legs"], whole["legs"]):
        assert [a[d] for d in ("surge", "heave", "yaw")] == pytest.approx([b[d] for d in ("surge", "heave", "yaw")])
    assert parts["cross_track_rms"] == pytest.approx(whole["cross_track_rms"], rel=1e-12)
    assert parts["steady_steps"] == whole["steady_steps"]
    assert parts["steps"] == whole["steps"] == n and parts["duration"] == pytest.approx(t[-1] - t[0])


def test_metrics_by_hand():
    """Three steps at 0, 1, 3 s: holds of 1, 2 and (the last) 2 s."""
    t = [0.0, 1.0, 3.0]
    e = np.array([[1.0, 0, 0], [-2.0, 0, 0], [2.0, 0, 0]])
    tau = np.array([[1.0, 0, 0], [3.0, 0, 0], [-1.0, 0, 0]])
    sat = np.array([[0, 0, 0], [1, 0, 0], [1, 0, 0]])
    m = run_metrics(t, e, tau, sat, [3.0, 4.0, 0.0], [(3.0, 1)], False, t_transient=0.5)["surge"]
    assert m["rms"] == pytest.approx(math.sqrt((1 + 4 + 4) / 3))
    assert m["iae"] == pytest.approx(1 * 1 + 2 * 2 + 2 * 2)
    assert m["effort_int_tau2"] == pytest.approx(1 * 1 + 9 * 2 + 1 * 2)
    assert m["total_variation"] == pytest.approx(2 + 4)
    assert m["time_saturated"] == pytest.approx(2 + 2)
    assert m["rms_after_transient"] == pytest.approx(math.sqrt((4 + 4) / 2))
    assert m["max_abs_after_transient"] == 2.0


@given(n=st.integers(0, 5000), cap=st.integers(2, 64).map(lambda c: 2 * c))
@settings(max_examples=50, deadline=None)
def test_the_row_store_keeps_at_most_cap_evenly_spaced_rows(n, cap):
    s = RowStore(1, cap)
    rows = np.arange(n, dtype=float).reshape(n, 1)
    for a in range(0, n, 97):
        s.add(rows[a:a + 97])
    kept = s.rows()[:, 0]
    assert kept.size <= cap
    assert np.array_equal(kept, rows[::s.stride, 0][:kept.size])     # every stride-th step from the first
    if n:
        assert kept.size >= min(n, cap // 2)                          # never thinner than half the cap


def _feed(log, n):
    for k in range(n):
        t = 0.1 * k
        key = round(t * 1e9)
        nav = NavState(t, t, 0.0, 1.0 + 0.01 * k, 0.0, 0.0, 0.1 * math.sin(t), 1.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        # per DOF: error, s, d_hat, B1-B5, saturated, tau
        log.add_state(key, [v for d in range(3) for v in (math.sin(t + d), 0, 0, 0, 0, 0, 0, 0, float(k % 7 == 0), 1)])
        log.add_tau(key, (math.cos(t), 0, 2 * math.cos(t), 0, 0, 3 * math.cos(t)))
        log.add_status(key, (2 + k // 500, math.sin(3 * t), 10.0, 0.0))

        class Ref:
            psi_d, r_d, z_d, z_dot_d, u_d, x_aim, y_aim = 0.1, 0.0, 1.0, 0.0, 1.0, t + 4, 0.0
        log.add_ref(key, Ref)
        log.add_nav(key, nav)


def test_a_decimated_run_log_has_the_metrics_of_every_step():
    full, small = RunLog(), RunLog(max_points=100)
    _feed(full, 3000)
    _feed(small, 3000)
    assert len(full) == len(small) == 3000
    assert small.metrics() == full.metrics()
    r, f = small.to_result(), full.to_result()
    assert r.t.size <= 100 and f.t.size == 3000
    np.testing.assert_array_equal(r.nav, f.nav[::small.stride][:r.t.size])
    assert [k for _, k in full.arrivals] == [1, 2, 3, 4, 5]            # target 2 -> 7 in 500-step legs


def test_parts_in_any_order_make_a_step_and_stale_parts_are_dropped():
    log = RunLog()
    _feed(log, 3)
    assert len(log) == 3
    nav = NavState(*([0.05] + [0.0] * 12))
    log.add_nav(round(0.05 * 1e9), nav)          # older than the latest step: never completes
    assert len(log) == 3 and log.last_key == round(0.2 * 1e9)
