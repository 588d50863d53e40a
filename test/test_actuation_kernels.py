"""The actuators' step kernels (core/kernels/actuation.py): the lag against its closed form and a quadrature,
the allocation against the weighted pseudo-inverse of B(u) taken afresh, and the numba binding against the
same code in CPython, bit for bit."""
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from auv_fsmc.core.kernels import actuation as K
from auv_fsmc.core.kernels.jit import COMPILED
from auv_fsmc.core.paths import config_dir
from auv_fsmc.core.thrusters import Allocator
from auv_fsmc.core.vehicle import load_vehicle

REMUS = load_vehicle(config_dir() / "vehicles/remus100.yaml")
WEIGHT = (1.0, 1.0, 1.0, 1.0, 1.0, 1.0)


@given(x0=st.floats(-50, 50), xc=st.floats(-50, 50), T=st.floats(0.01, 5.0), dt=st.floats(0.001, 1.0))
@settings(max_examples=200, deadline=None)
def test_the_lag_without_its_rate_limit_is_the_exact_first_order_response_and_its_mean(x0, xc, T, dt):
    """x1 = x_c + (x0 - x_c) e^{-dt/T}, and the mean over the step the integral of that response over dt
    (scipy's quad), when the rate limit does not bind."""
    x1, mean = K.lag_step(x0, xc, T, 1e9, dt)
    assert x1 == pytest.approx(xc + (x0 - xc) * math.exp(-dt / T), rel=1e-12, abs=1e-12)
    integral = quad(lambda t: xc + (x0 - xc) * math.exp(-t / T), 0.0, dt, epsabs=1e-13)[0]
    assert mean == pytest.approx(integral / dt, rel=1e-9, abs=1e-9)


@given(x0=st.floats(-50, 50), xc=st.floats(-50, 50), T=st.floats(0.0, 5.0), rate=st.floats(0.01, 100.0),
       dt=st.floats(0.001, 1.0))
@settings(max_examples=200, deadline=None)
def test_the_lag_never_moves_faster_than_its_rate_and_never_past_its_command(x0, xc, T, rate, dt):
    x1, mean = K.lag_step(x0, xc, T, rate, dt)
    assert abs(x1 - x0) <= rate * dt * (1 + 1e-12) + 1e-12
    assert min(x0, xc) - 1e-12 <= x1 <= max(x0, xc) + 1e-12
    assert min(x0, x1) - 1e-12 <= mean <= max(x0, x1) + 1e-12


def test_a_bank_clips_its_commands_and_a_command_inside_the_dead_band_gives_nothing():
    lp = K.LagParams(np.array([-10.0, -1.0]), np.array([10.0, 1.0]), np.array([0.5, 0.0]), np.array([0.0, 0.0]),
                     np.array([1e9, 1e9]))
    x1, mean = K.lag_bank_step(lp, np.zeros(2), np.array([0.4, 5.0]), 0.1)
    assert list(x1) == [0.0, 1.0] and list(mean) == [0.0, 1.0]
    x1, _ = K.lag_bank_step(lp, np.zeros(2), np.array([-99.0, -0.01]), 0.1)
    assert list(x1) == [-10.0, -0.01]


def _pinv_of_B_of_u(a, u):
    """f = W^-1/2 (Q^1/2 B(u) W^-1/2)^+ Q^1/2 tau's matrix, taken afresh from B(u) (core/thrusters.py)."""
    q, w = np.sqrt(np.asarray(WEIGHT)), np.ones(a.B.shape[1] + len(a.fins))
    B = np.hstack((a.B, abs(u) * u * a._fin_cols))
    return B, np.linalg.pinv(q[:, None] * B / np.sqrt(w)[None, :]) * q[None, :] / np.sqrt(w)[:, None]


@given(tau=st.lists(st.floats(-30, 30), min_size=6, max_size=6), u=st.floats(0.2, 2.5))
@settings(max_examples=100, deadline=None)
def test_the_remus_allocation_is_the_weighted_pseudo_inverse_of_b_of_u(tau, u):
    """On the REMUS's propeller, rudder and stern planes: the kernel's f is the pseudo-inverse of B(u) applied to
    tau (to 1e-9 of its scale), and the wrench it reports is B(u) f."""
    a = Allocator(REMUS.thrusters, WEIGHT, REMUS.fins)
    t, f, made, inside = K.allocate_unbounded(a.params, np.array(tau), u)
    B, P = _pinv_of_B_of_u(a, u)
    want = P @ np.array(tau)
    assert np.allclose(f, want, rtol=1e-9, atol=1e-9 * max(1.0, np.abs(want).max()))
    assert np.allclose(made, B @ f, rtol=1e-12, atol=1e-12 * max(1.0, np.abs(made).max()))
    assert inside == bool(np.all(f >= a.lo) and np.all(f <= a.hi))


def test_without_flow_the_fins_give_nothing_and_the_propeller_answers():
    """At u = 0 the fins are held at zero and the propeller's f is its own least-squares answer, pinv(B) tau."""
    a = Allocator(REMUS.thrusters, WEIGHT, REMUS.fins)
    tau = np.array([5.0, 0.0, 0.0, 0.0, 1.0, 1.0])
    _, f, made, _ = K.allocate_unbounded(a.params, tau, 0.0)
    m = len(REMUS.thrusters)
    assert np.all(f[m:] == 0.0)
    assert np.allclose(f[:m], np.linalg.pinv(a.B) @ tau, rtol=1e-12)
    assert np.allclose(made, a.B @ f[:m], rtol=1e-12)


def test_the_in_place_steps_on_reused_buffers_equal_the_steps_on_new_arrays():
    """What the mission loop runs (allocate_into, actuators_step: buffers written step after step, the banks'
    states in place) equals allocate and lag_bank_step on new arrays at every step of a random sequence, the
    buffers NaN at the start, no flow (the fins' slots then zero, not last step's) and saturation within it."""
    a = Allocator(REMUS.thrusters, WEIGHT, REMUS.fins)
    ap, m, k = a.params, len(REMUS.thrusters), len(REMUS.fins)
    lp = K.LagParams(np.full(m, -20.0), np.full(m, 20.0), np.zeros(m), np.full(m, 0.2), np.full(m, 50.0))
    fp = K.LagParams(np.full(k, -0.3), np.full(k, 0.3), np.zeros(k), np.full(k, 0.05), np.full(k, 2.0))
    t, cmd, made, w, f_mean, d_mean = (np.full(n, np.nan) for n in (6, m + k, 6, 6, m, k))
    f, delta = np.zeros(m), np.zeros(k)
    f_new, delta_new = f.copy(), delta.copy()
    rng = np.random.default_rng(11)
    saturated = 0
    for i in range(400):
        tau = rng.uniform(-40, 40, 6) * (1.0 if i % 2 else 0.02)
        u = 0.0 if i % 7 == 0 else float(rng.uniform(-0.5, 2.5))
        sat = K.allocate_into(ap, tau, u, t, cmd, made)
        want_cmd, want_made, want_sat = K.allocate(ap, tau, u)
        assert (sat, cmd.tolist(), made.tolist()) == (want_sat, want_cmd.tolist(), want_made.tolist()), i
        saturated += sat
        K.actuators_step(lp, fp, ap.B, f, delta, cmd, 0.1, f_mean, w, d_mean)
        f_new, want_f_mean = K.lag_bank_step(lp, f_new, cmd[:m], 0.1)
        delta_new, want_d_mean = K.lag_bank_step(fp, delta_new, cmd[m:], 0.1)
        assert f.tolist() == f_new.tolist() and delta.tolist() == delta_new.tolist(), i
        assert f_mean.tolist() == want_f_mean.tolist() and d_mean.tolist() == want_d_mean.tolist(), i
        assert w.tolist() == K.wrench_of(ap.B, want_f_mean).tolist(), i
    assert 40 < saturated < 360


def _cases(n=300, seed=4):
    """Random inputs for the kernels, the same in both processes."""
    rng = np.random.default_rng(seed)
    lag = [(rng.uniform(-20, 20, 3).tolist(), rng.uniform(-40, 40, 3).tolist(), float(rng.uniform(0.01, 0.5)))
           for _ in range(n)]
    alloc = [(rng.uniform(-40, 40, 6).tolist(), float(rng.uniform(-0.5, 2.5))) for _ in range(n)]
    alloc += [(rng.uniform(-2, 2, 6).tolist(), float(rng.uniform(1.0, 2.5))) for _ in range(n)]    # within bounds
    return lag, alloc


def _outputs():
    """Every kernel's outputs on _cases, as lists of floats (what the other binding must give bit for bit)."""
    a = Allocator(REMUS.thrusters, WEIGHT, REMUS.fins)
    lp = K.LagParams(np.array([-20.0, -1.0, -5.0]), np.array([20.0, 1.0, 5.0]), np.array([0.3, 0.0, 0.0]),
                     np.array([0.1, 0.0, 0.7]), np.array([50.0, 2.0, 3.0]))
    lag, alloc = _cases()
    out = []
    for x, c, dt in lag:
        x1, mean = K.lag_bank_step(lp, np.array(x), np.array(c), dt)
        out.append(x1.tolist() + mean.tolist())
    for tau, u in alloc:
        t, f, made, inside = K.allocate_unbounded(a.params, np.array(tau), u)
        out.append(t.tolist() + f.tolist() + made.tolist() + [float(inside)])
        f, made, saturated = K.allocate(a.params, np.array(tau), u)      # the bounded solver where it is needed
        out.append(f.tolist() + made.tolist() + [float(saturated)])
    assert 0.2 < np.mean([o[-1] for o in out[len(lag) + 1::2]]) < 0.9   # both the bounded and the unbounded case
    return out


@pytest.mark.skipif(not COMPILED, reason="numba is not installed: only the CPython binding exists here")
def test_the_numba_binding_equals_cpython_bit_for_bit():
    code = "import json, test_actuation_kernels as t; print(json.dumps(t._outputs()))"
    env = dict(os.environ, AUV_FSMC_KERNELS="python", PYTHONPATH=os.path.dirname(__file__))
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, env=env)
    assert r.returncode == 0, r.stderr[-2000:]
    py = json.loads(r.stdout)
    nb = _outputs()
    assert len(py) == len(nb)
    differ = [i for i, (a, b) in enumerate(zip(py, nb)) if a != b]
    assert not differ, (len(differ), differ[:5], py[differ[0]], nb[differ[0]])


@pytest.mark.skipif(not COMPILED, reason="numba is not installed: only the CPython binding exists here")
def test_a_compiled_kernel_compiles_the_kernels_it_calls_at_its_first_call(tmp_path):
    """kernels/jit.py compiles at the first call, with an empty cache here: allocate is compiled then, and the
    bounded solver it calls is typed and compiled from inside it (a Kernel seen by numba as its dispatcher), not
    run in CPython; the outputs are the cached binding's (which test_the_numba_binding_equals_cpython... holds to
    CPython's)."""
    code = """if True:
        import json, test_actuation_kernels as t
        from auv_fsmc.core.kernels import box_lsq
        out = t._outputs()
        assert t.K.allocate.dispatcher.signatures and box_lsq.box_lsq.dispatcher.signatures
        print(json.dumps(out))
    """
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path), PYTHONPATH=os.path.dirname(__file__))
    env.pop("AUV_FSMC_KERNELS", None)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, env=env)
    assert r.returncode == 0, r.stderr[-2000:]
    assert json.loads(r.stdout) == _outputs()
    assert list(tmp_path.rglob("*.nbi")), "nothing was compiled into the empty cache"


def test_a_kernel_takes_its_arguments_by_name_as_the_plain_function_does():
    """A Kernel (compiled at its first call) passes keywords on as the CPython function takes them."""
    args = dict(x0=1.0, xc=2.0, T=0.5, rate=10.0, dt=0.1)
    assert K.lag_step(**args) == K.lag_step(1.0, 2.0, 0.5, 10.0, 0.1) == getattr(K.lag_step, "py_func",
                                                                                 K.lag_step)(**args)


def test_a_process_that_calls_no_compiled_kernel_does_not_import_numba():
    """numba costs a process about 65 MiB: the nodes whose per-message objects run on CPython (every node's
    module, a guidance and a controller built from the paper's scenario and stepped) never import it."""
    code = """if True:
        import sys
        from auv_fsmc.nodes import fsmc_controller, los_guidance, nav_filter, nav_sensors, plant_sim
        from auv_fsmc.nodes import thruster_allocator
        from auv_fsmc.recording import recorder_node
        from auv_fsmc.core.scenario import Scenario
        sc = Scenario.from_params_file(None)
        p, g, c = sc.build()
        nav = p.measure()
        c.step(nav, g.update(nav))
        print(sorted(m for m in sys.modules if m.split(".")[0] == "numba"))
    """
    env = {k: v for k, v in os.environ.items() if k != "AUV_FSMC_KERNELS"}    # auto: numba where installed
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, env=env)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.strip() == "[]", r.stdout[:500]


@pytest.mark.skipif(not COMPILED, reason="numba is not installed: only the CPython binding exists here")
@pytest.mark.parametrize("cache_dir", [False, True], ids=["in the package", "NUMBA_CACHE_DIR"])
def test_an_edit_to_a_kernel_that_a_cached_kernel_calls_is_compiled_in(tmp_path, cache_dir):
    """numba checks a cached kernel against its own file only: after box_lsq.py changes, the cached allocate
    (actuation.py unchanged) must not keep the old solver (kernels/numba_cache.py's stamp, checked at a Kernel's
    first call), wherever numba caches. A copy of the package, run, its solver edited to halve its answer, run
    again."""
    import shutil
    root = Path(__file__).resolve().parents[1]
    for d in ("auv_fsmc", "config"):
        shutil.copytree(root / d, tmp_path / d, ignore=shutil.ignore_patterns("__pycache__"))
    code = """if True:
        import numpy as np
        from auv_fsmc.core.kernels import actuation as K
        from auv_fsmc.core.paths import config_dir
        from auv_fsmc.core.thrusters import Allocator
        from auv_fsmc.core.vehicle import load_vehicle
        v = load_vehicle(config_dir() / "vehicles/remus100.yaml")
        a = Allocator(v.thrusters, (1.0,) * 6, v.fins)
        f, made, saturated = K.allocate(a.params, np.array((200.0, 0.0, 50.0, 0.0, 0.0, 40.0)), 1.5)
        assert saturated
        print(repr(float(f[0])))
    """
    env = dict(os.environ, PYTHONPATH=str(tmp_path))
    for k in ("AUV_FSMC_KERNELS", "NUMBA_CACHE_DIR"):
        env.pop(k, None)
    if cache_dir:
        env["NUMBA_CACHE_DIR"] = str(tmp_path / "numba-cache")

    def first_thrust():
        r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, env=env,
                           cwd=tmp_path)
        assert r.returncode == 0, r.stderr[-2000:]
        return float(r.stdout)

    before = first_thrust()
    src = tmp_path / "auv_fsmc/core/kernels/box_lsq.py"
    text = src.read_text()
    assert text.count("            return x, iterations\n") == 1
    src.write_text(text.replace("            return x, iterations\n", "            return x * 0.5, iterations\n"))
    assert first_thrust() == 0.5 * before != 0.0
    if cache_dir:
        assert list((tmp_path / "numba-cache").rglob("*.nbi")), "numba did not cache in NUMBA_CACHE_DIR"
