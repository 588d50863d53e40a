"""The batch engine: many vehicles stepped together by the one-vehicle code, each flying the
mission its own scenario flies alone."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_fsmc.core.batch import build_batch, simulate_batch
from auv_fsmc.core.disturbances import _BatchNormalStream, _NormalStream
from auv_fsmc.core.errors import ConfigError
from auv_fsmc.core.metrics import DOF_NAMES
from auv_fsmc.core.scenario import Scenario
from auv_fsmc.core.simulator import simulate
from auv_fsmc.study.campaign import draw

N = 5


def scenarios(mode, n=N, seed=3):
    out = []
    for i in range(n):
        ov = draw(seed, i)   # disturbance, current, mismatch, offsets, noise, seed: all differ per vehicle
        ov["fsmc_controller"]["mode"] = mode
        out.append(Scenario.from_params_file(None, ov))
    return out


numba = pytest.importorskip("numba", reason="the fast extra (numba) is not installed: `make test` installs it")
ENGINES = [pytest.param(False, id="numpy-batch"), pytest.param(True, id="compiled-one-by-one")]


@pytest.mark.parametrize("compiled", ENGINES)
@pytest.mark.parametrize("mode", ["fsmc", "smc_tanh", "pid"])
def test_each_vehicle_of_a_batch_flies_its_own_single_run(mode, compiled):
    """The numpy batch to rounding (1e-9), the compiled vehicles bit for bit."""
    scs = scenarios(mode)
    batch = simulate_batch(scs, full=True, compiled=compiled)
    tol = 0.0 if compiled else 1e-9
    assert len({int(k) for k in batch.steps}) > 1      # the missions end at different steps
    for j, sc in enumerate(scs):
        one, b = simulate(sc), batch.result(j)
        assert b.nav.shape == one.nav.shape
        for name in ("nav", "nav_true", "ref", "tau", "error", "s", "d_hat", "B"):
            np.testing.assert_allclose(getattr(b, name), getattr(one, name), rtol=0, atol=tol, err_msg=name)
        assert b.arrivals == one.arrivals and b.complete == one.complete
        assert (b.saturated == one.saturated).all()
        m1, mb = one.metrics(), batch.metrics(j)
        for d in DOF_NAMES:
            # (the logs are equal; numpy sums a strided batch column in another order than a run's)
            assert mb[d] == pytest.approx(m1[d], rel=1e-12 if compiled else 1e-9, abs=1e-12)


def test_the_sign_law_amplifies_rounding_but_keeps_the_route():
    """The chattering sgn loop is sensitive to rounding: a last-bit difference between numpy's
    and math's sin grows over tens of seconds (to centimetres by t = 60 s, metres later). The runs
    agree to rounding at first, both finish, and they pass the same waypoints in the same order;
    a waypoint's verdict is not kept (seen: one run reaches waypoint 4 and the other misses it by
    2.7 m), which is why a single SMC-sgn run is no evidence and the study judges it over a
    campaign."""
    scs = scenarios("smc_sign", n=3)
    batch = simulate_batch(scs, full=True, compiled=False)
    for j, sc in enumerate(scs):
        one, b = simulate(sc), batch.result(j)
        np.testing.assert_allclose(b.nav[:100], one.nav[:100], rtol=0, atol=1e-9)   # the first 10 s
        assert b.complete and one.complete
        passed = lambda r: sorted([k for _, k in r.arrivals] + [k for k, _ in r.misses])  # noqa: E731
        assert passed(b) == passed(one) == list(range(1, len(sc.guidance["waypoints"]) // 3))


@pytest.mark.parametrize("compiled", ENGINES)
def test_vehicles_do_not_influence_each_other(compiled):
    """Vehicle 2 alone, or among others in another order: bit-identical."""
    scs = scenarios("fsmc")
    full = simulate_batch(scs, full=True, compiled=compiled)
    part = simulate_batch([scs[4], scs[2]], full=True, compiled=compiled)
    a, b = full.result(2), part.result(1)
    assert np.array_equal(a.nav, b.nav) and np.array_equal(a.tau, b.tau) and np.array_equal(a.B, b.B)


def test_a_batch_needs_one_route_vehicle_and_mode():
    base = Scenario.from_params_file()
    for node, key, value in (("fsmc_controller", "mode", "smc_tanh"), ("los_guidance", "lookahead", 6.0),
                             ("plant_sim", "disturbance", "paper"), ("plant_sim", "dt", 0.05)):
        other = Scenario.from_params_file(None, {node: {key: value}})
        with pytest.raises(ConfigError, match=f"same {node}.{key} for all scenarios"):
            build_batch([base, other])
    six = Scenario.from_params_file(None, {"plant_sim": {"model": "fossen6dof"}})
    with pytest.raises(ConfigError, match="plant_sim.model = 'fossen6dof' is not allowed in a batch"):
        build_batch([six, six])


@pytest.mark.parametrize("compiled", ENGINES)
def test_result_needs_the_full_logs(compiled):
    b = simulate_batch(scenarios("fsmc", n=2), t_max=5.0, compiled=compiled)
    assert len(b) == 2 and (b.steps == 51).all()
    with pytest.raises(ValueError, match="full=True"):
        b.result(0)


@settings(max_examples=25, deadline=None)
@given(width=st.integers(1, 12), n=st.integers(1, 6), rows=st.integers(1, 80), seed=st.integers(0, 2**31))
def test_the_batch_noise_stream_gives_each_vehicle_its_own_numbers(width, n, rows, seed):
    singles = [_NormalStream(np.random.default_rng([seed, j]), width) for j in range(n)]
    together = _BatchNormalStream([_NormalStream(np.random.default_rng([seed, j]), width) for j in range(n)])
    for _ in range(rows):
        got = together.next()
        assert got.shape == (width, n)
        np.testing.assert_array_equal(got.T, [s.next() for s in singles])


def test_a_compiled_batch_on_several_processes_is_the_batch_on_one():
    """The vehicles shared among forked workers (shared memory) give the same arrays, bit for bit, and the same
    records, as one process flying them all; each is its own single run."""
    scs = scenarios("fsmc", n=6)
    one = simulate_batch(scs, full=True, compiled=True, workers=1)
    many = simulate_batch(scs, full=True, compiled=True, workers=3)
    assert np.array_equal(one.steps, many.steps) and np.array_equal(one.t, many.t)
    for name in ("error", "tau", "saturated", "cross_track", "target", "nav", "nav_true", "tau6"):
        assert np.array_equal(getattr(one, name), getattr(many, name)), name
    for key in one.full:
        assert np.array_equal(one.full[key], many.full[key]), key
    assert (one.arrivals, one.misses, one.arrival_distances) == (many.arrivals, many.misses, many.arrival_distances)
    assert np.array_equal(one.complete, many.complete) and np.array_equal(one.circling, many.circling)
    single = simulate(scs[5])
    assert np.array_equal(many.result(5).nav, single.nav) and many.result(5).arrivals == single.arrivals


def test_a_failing_batch_worker_is_reported_not_lost(monkeypatch):
    """A worker's exception comes back with its traceback; a worker's non-finite run sends the vehicle to the
    objects, which say what happened (here they fly it, so the compiled run's failure is named)."""
    from auv_fsmc.core import fastloop
    real, calls = fastloop.run, [0]

    def failing(kind):
        def run(*args, **kw):
            calls[0] += 1
            if calls[0] >= 2:        # the parent flies vehicle 0 (call 1); each worker fails on its first
                if kind == "raise":
                    raise RuntimeError("boom in a worker")
                return None          # what a non-finite compiled run returns
            return real(*args, **kw)
        return run

    scs = scenarios("fsmc", n=4)
    monkeypatch.setattr(fastloop, "run", failing("raise"))
    with pytest.raises(RuntimeError, match="(?s)a batch worker failed.*boom in a worker"):
        simulate_batch(scs, compiled=True, workers=2)
    calls[0] = 0
    monkeypatch.setattr(fastloop, "run", failing("nonfinite"))
    with pytest.raises(ArithmeticError, match="scenario 1: the compiled run went non-finite, the objects' did not"):
        simulate_batch(scs, compiled=True, workers=2)


@pytest.mark.parametrize("workers", [0, -1, 1.5, True, "2"])
def test_a_batch_refuses_a_worker_count_that_is_not_one_or_more(workers):
    with pytest.raises(ValueError, match=f"workers = {workers!r} is not allowed: must be an integer >= 1"):
        simulate_batch(scenarios("fsmc", n=2), t_max=1.0, workers=workers)


def _batch_steps(n):
    return simulate_batch(scenarios("fsmc", n=n), t_max=3.0, compiled=True).steps.tolist()


def test_a_batch_in_a_process_pools_worker_runs_there():
    """A multiprocessing.Pool's worker is daemonic and may not fork workers of its own: the batch runs in it
    (the default workers)."""
    import multiprocessing
    with multiprocessing.get_context("fork").Pool(1) as pool:
        assert pool.apply_async(_batch_steps, (3,)).get(timeout=300) == [31, 31, 31]
