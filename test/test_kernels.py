"""The kernels' three bindings (core/kernels): one source, the same numbers.

python binds the source's code objects to plain floats, numpy to arrays (N,), numba compiles
them. Stated bounds: numba vs python bit for bit (no fused multiply-add, no hypot or ** 0.5 in
the kernels: docs/kernels.md); numpy vs python 1e-12 relative (numpy's exp, tanh and atan2 differ
from the C library's in the last bit)."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_fsmc.core import kernels
from auv_fsmc.core.control import MODES
from auv_fsmc.core.fuzzy import exponent_lines, shift_free_band
from auv_fsmc.core.kernels import law, rebind

numba = pytest.importorskip("numba", reason="the fast extra (numba) is not installed: `make test` installs it")
LINES = exponent_lines()
Q, L = tuple(q for q, _ in LINES), tuple(li for _, li in LINES)
BAND = shift_free_band(LINES)
TOL = 1e-12


def test_mode_numbers_are_the_controller_modes():
    assert (law.PID, law.SMC_SIGN, law.SMC_TANH, law.FSMC) == tuple(MODES.index(m) for m in
                                                                   ("pid", "smc_sign", "smc_tanh", "fsmc"))


@pytest.mark.parametrize("name", kernels.BINDINGS)
def test_every_binding_runs_the_source_code_objects(name):
    """One implementation: a bound kernel is the source's code object, not a copy."""
    K = kernels.load(name)
    for module in rebind.SOURCES:
        for fn in rebind.kernel_names(module):
            bound = getattr(K, fn)
            code = bound.py_func.__code__ if name == "numba" else bound.__code__
            assert code is rebind._source(getattr(module, fn)).__code__, fn


def _close(a, b, tol=TOL):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape
    assert np.all((a == b) | (np.abs(a - b) <= tol * np.maximum(1.0, np.abs(b)))), (a, b)


def _same(a, b):
    """Bit for bit (NaN where NaN)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert a.shape == b.shape and np.array_equal(a, b, equal_nan=True), (a, b)


finite = st.floats(-50.0, 50.0, allow_nan=False)
small = st.floats(0.01, 20.0)


@settings(max_examples=200, deadline=None)
@given(mode=st.sampled_from(MODES), first=st.booleans(), e=st.tuples(finite, finite, finite, finite, finite),
       gains=st.tuples(small, small, small, small, small), model=st.tuples(small, small, finite),
       limit=st.floats(0.1, 1e3), has=st.booleans(), s_p=finite, sat_p=st.booleans(),
       B=st.lists(st.floats(-5.0, 5.0), min_size=5, max_size=5), I=finite)
def test_the_law_agrees_on_all_three_bindings(mode, first, e, gains, model, limit, has, s_p, sat_p, B, I):
    """Random DOF inputs: python, numpy (N = 3, the same vehicle thrice) and numba give the same
    s, d_hat, tau, saturation, basis and weights."""
    err, err_dot, xd, acc_d, coupling = e
    lam, k, phi, theta, d_max = gains
    m, X, c = model
    eps_p = law.basis_into(s_p, Q, L, BAND, [0.0] * 5)
    results = {}
    for name in kernels.BINDINGS:
        K = kernels.load(name)
        if name == "numpy":
            vec = lambda v: np.full(3, v)    # noqa: E731
            args = [vec(a) for a in (err, err_dot, xd, acc_d, coupling)]
            Bc, ec, spc, satc, Ic = np.tile(B, (3, 1)).T, np.tile(eps_p, (3, 1)).T, vec(s_p), np.full(3, sat_p), vec(I)
        else:
            args = [err, err_dot, xd, acc_d, coupling]
            Bc = kernels.container(K, B)
            ec = kernels.container(K, eps_p)
            spc, satc, Ic = s_p, sat_p, I
        if mode == "pid":
            out = K.pid_dof(first, *args, limit, lam, k, phi, theta, d_max, m, X, c, 0.1, has, spc, satc, Ic)
        else:
            out = K.smc_dof(MODES.index(mode), first, *args, limit, lam, k, phi, theta, d_max, m, X, c, 0.1, 0.1,
                            has, spc, ec, satc, Bc, Q, L, BAND, K.rows(5, args[0]), K.rows(5, args[0]))
        if name == "numpy":      # vehicle 0 of the batch
            out = tuple(np.asarray(o)[..., 0] if np.ndim(o) else o for o in out)
        results[name] = out
    for a, b in zip(results["numpy"], results["python"]):
        _close(a, b)
    for a, b in zip(results["numba"], results["python"]):
        _same(a, b)


@given(st.floats(allow_nan=False, allow_infinity=True))
def test_the_basis_agrees_far_out(s):
    """Beyond the shift-free band (the shifted softmax) as well as inside it."""
    ref = law.basis_into(s, Q, L, BAND, [0.0] * 5)
    nb = kernels.load("numba")
    _same(nb.basis_into(s, Q, L, BAND, np.zeros(5)), ref)
    npb = kernels.load("numpy")
    _close(npb.basis_into(np.array([s, 0.0]), Q, L, BAND, np.zeros((5, 2)))[:, 0], ref)


def test_the_binding_is_chosen_by_the_environment(monkeypatch):
    monkeypatch.setenv(kernels.ENV, "python")
    assert kernels.scalar().__name__.endswith("bound_python")
    monkeypatch.setenv(kernels.ENV, "numba")
    assert kernels.scalar_name() == "numba"
    monkeypatch.setenv(kernels.ENV, "numbaa")
    with pytest.raises(ValueError, match="AUV_FSMC_KERNELS = 'numbaa'"):
        kernels.scalar()
    monkeypatch.delenv(kernels.ENV)
    assert kernels.scalar_name() == "numba"       # numba is installed (importorskip above)
    assert math.isfinite(kernels.scalar().estimate(kernels.container(kernels.scalar(), [1.0] * 5),
                                                   kernels.container(kernels.scalar(), [0.2] * 5)))


P_PAPER = (215.0, 265.0, 265.0, 80.0, 265.0, 215.0, 133.5, 21.0, 33.0, 33.0, 12.0)
state = st.tuples(*[st.floats(-20.0, 20.0)] * 3, st.floats(-7.0, 7.0), *[st.floats(-3.0, 3.0)] * 4)
wrench = st.tuples(*[st.floats(-500.0, 500.0)] * 6)


@settings(max_examples=200, deadline=None)
@given(x=state, tau=wrench, A=wrench, phase=st.floats(-4.0, 4.0), sinusoid=st.booleans(),
       vc=st.tuples(*[st.floats(-1.0, 1.0)] * 3), still=st.booleans(), t=st.floats(0.0, 1e4))
def test_the_paper_rk4_step_agrees_on_all_three_bindings(x, tau, A, phase, sinusoid, vc, still, t):
    dist = (A, 0.1, phase, sinusoid)
    vc = (0.0, 0.0, 0.0) if still else vc
    ref = kernels.load("python").rk4(t, x, 0.1, (tau, dist, vc, still, P_PAPER))
    _same(kernels.load("numba").rk4(t, x, 0.1, (tau, dist, vc, still, P_PAPER)), ref)
    vec = lambda c: tuple(np.full(2, v) for v in c)    # noqa: E731
    out = kernels.load("numpy").rk4(t, vec(x), 0.1, (vec(tau), (vec(A), 0.1, phase, sinusoid), vec(vc), still,
                                                      P_PAPER))
    _close([o[0] for o in out], ref)


def test_still_water_is_the_zero_current_bit_for_bit():
    """The still-water branch only skips terms that are exactly zero without a current."""
    K = kernels.load("python")
    x, tau, d = (1.0, 2.0, 3.0, 0.7, 1.1, -0.2, 0.1, 0.05), (10.0, 1.0, 5.0, 0.0, 0.0, 1.0), (3.0, 0.0, 1.0, 0, 0, .2)
    assert K.paper_rates(x, tau, d, (0.0, 0.0, 0.0), True, P_PAPER) == K.paper_rates(x, tau, d, (0.0, 0.0, 0.0),
                                                                                    False, P_PAPER)


def test_without_numba_everything_runs_in_cpython(monkeypatch):
    """A machine without the fast extra: auto picks python, simulate and the batch run (the numpy
    batch), and the results are the compiled ones."""
    from auv_fsmc.core.batch import simulate_batch
    from auv_fsmc.core.scenario import Scenario
    from auv_fsmc.core.simulator import simulate
    monkeypatch.delenv(kernels.ENV, raising=False)
    sc = Scenario.from_params_file(None, {"plant_sim": {"t_max": 30.0}})
    compiled = simulate(sc)
    monkeypatch.setattr(kernels, "numba_available", lambda: False)
    assert kernels.scalar_name() == "python"
    monkeypatch.setenv(kernels.ENV, "numba")        # asked for, but absent: refused by name, not an ImportError
    with pytest.raises(ValueError, match="AUV_FSMC_KERNELS = 'numba' needs numba"):
        kernels.scalar_name()
    monkeypatch.delenv(kernels.ENV)
    plain = simulate(sc)
    assert np.array_equal(plain.nav, compiled.nav) and np.array_equal(plain.tau, compiled.tau)
    b = simulate_batch([sc, sc], full=True)        # the numpy batch (compiled=None: numba "absent")
    np.testing.assert_allclose(b.result(1).nav, compiled.nav, rtol=0, atol=1e-9)


def test_the_kernels_import_nothing_of_the_project_but_each_other():
    """A leaf package: what a binding compiles can only be kernels and their primitives."""
    import ast
    from pathlib import Path
    allowed = {"math", "types", "typing", "importlib", "os", "hashlib", "pathlib", "numpy", "numba", "sys", "shutil",
               "functools"}
    folder = Path(kernels.__file__).parent
    for f in folder.glob("*.py"):
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.ImportFrom):
                assert (node.level == 1 and node.module is None) or (node.level == 1 and "." not in node.module) \
                    or (node.level == 0 and node.module.split(".")[0] in allowed), (f.name, node.module, node.level)
            elif isinstance(node, ast.Import):
                assert all(a.name.split(".")[0] in allowed for a in node.names), (f.name, [a.name for a in node.names])


@settings(max_examples=200, deadline=None)
@given(nav=st.tuples(*[st.floats(-30.0, 30.0)] * 3, st.floats(-0.2, 0.2), st.floats(-0.2, 0.2),
                     st.floats(-3.2, 3.2), *[st.floats(-2.0, 2.0)] * 6),
       end=st.tuples(st.floats(-30.0, 30.0), st.floats(-30.0, 30.0), st.floats(0.0, 10.0)),
       vertical=st.booleans(), e_int=st.floats(-5.0, 5.0), repos=st.booleans(), complete=st.booleans(),
       sigma=st.sampled_from([0.0, 0.5]), profile=st.booleans(), capture=st.booleans())
def test_the_guidance_agrees_on_all_three_bindings(nav, end, vertical, e_int, repos, complete, sigma, profile,
                                                   capture):
    """Eq. 4-6 with ILOS, pursuit (and waypoint capture), the vertical-leg hold, the speed profile and the finished
    hold."""
    from auv_fsmc.core.guidance import leg_table
    from auv_fsmc.core.speed_profile import SpeedProfile
    nav = (10.0,) + nav
    start = (0.0, 0.0, 2.0)
    stop = (0.0, 0.0, end[2] + 3.0) if vertical else end
    wps = [(-10.0, 0.0, 2.0), start, stop]
    if math.dist(start, stop) < 1e-3:
        return
    leg = leg_table(wps, SpeedProfile() if profile else None)[1]
    prof = (profile, 0.1, 0.2, 0.2)
    args = (leg, e_int, repos, complete, 0.1, 4.0, capture, sigma, 0.2, 1.0, 1.0, prof, stop[2])
    ref = kernels.load("python").los_setpoints(nav, *args)
    nb = kernels.load("numba").los_setpoints(nav, np.array(leg, dtype=float), *args[1:])
    for a, b in zip(nb, ref):
        _same(a, b)
    vec = lambda v: np.full(2, v)    # noqa: E731
    out = kernels.load("numpy").los_setpoints(tuple(vec(v) for v in nav), np.array(leg, dtype=float)[:, None]
                                              * np.ones(2), vec(e_int), np.full(2, repos), np.full(2, complete),
                                              *args[4:])
    for a, b in zip(out, ref):
        _close(np.asarray(a, dtype=float)[..., 0] if np.ndim(a) else a, b)


def _track(rng, times, level):
    """A random odometry track over the short-legged route ROUTE: a walk at about 1 m/s with noise that turns for
    the next waypoint 0.3-1 m before each (inside or outside its 0.5 m sphere), the heading swinging, and a few far
    jumps (outliers); times: the stamps (a batch shares them); level: roll and pitch exactly zero."""
    p, psi, out = np.array(ROUTE[0], dtype=float) + rng.normal(0.0, 0.5, 3), 0.0, []
    goal, turn_at = 1, rng.uniform(0.3, 1.0, len(ROUTE))     # beyond the 0.5 m sphere: a miss
    for t in times:
        d = np.array(ROUTE[goal]) - p
        if np.linalg.norm(d) < turn_at[goal] and goal + 1 < len(ROUTE):
            goal += 1
        step = 0.1 * d / max(np.linalg.norm(d), 1e-9) + rng.normal(0.0, 0.05, 3)
        p = p + step
        psi = float(np.arctan2(step[1], step[0]) + rng.normal(0.0, 0.3))
        shown = p + (rng.normal(0.0, 30.0, 3) if rng.random() < 0.05 else 0.0)
        att = (0.0, 0.0) if level else tuple(map(float, rng.normal(0.0, 0.05, 2)))
        out.append((t, *map(float, shown), *att, psi, *map(float, rng.normal([1.0, 0.0, 0.0, 0.0, 0.0, 0.0], 0.1))))
    return out


ROUTE = [(0.0, 0.0, 1.0), (3.0, 0.0, 1.0), (3.0, 3.0, 2.0), (3.0, 3.0, 4.0), (0.0, 4.0, 4.0)]


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), ref_on=st.booleans(), profile=st.booleans(), level=st.booleans(),
       sigma=st.sampled_from([0.0, 0.5]))
def test_a_guidance_step_agrees_on_all_three_bindings(seed, ref_on, profile, level, sigma):
    """kernels/los.py's guidance_step (the objects' and the compiled loop's one guidance update) over random tracks:
    arrivals, misses, outliers, restarts of the time base, vertical legs, the reference model or the raw LOS. numba
    equals python bit for bit; a batch of three tracks in numpy equals each track's python run to TOL."""
    from auv_fsmc.core.guidance import LOSGuidance
    from auv_fsmc.core.refmodel import ReferenceModelConfig
    from auv_fsmc.core.speed_profile import SpeedProfile
    rng = np.random.default_rng(seed)
    times = np.cumsum(np.where(rng.random(120) < 0.05, 0.0, 0.1)).tolist()    # with pauses (dt 0)
    tracks = [_track(rng, times, level) for _ in range(3)]
    make = dict(waypoints=ROUTE, acceptance_radius=0.5, lookahead=2.0, ilos_sigma=sigma,
                reference=ReferenceModelConfig() if ref_on else None, profile=SpeedProfile() if profile else None)
    K_py, K_nb, K_np = (kernels.load(b) for b in ("python", "numba", "numpy"))
    runs = []
    for track in tracks:
        g = LOSGuidance(**make)
        gp_nb = g.params._replace(legs=np.array(g.params.legs, dtype=float))
        gs_py = gs_nb = g.state
        rec_py = [[math.nan] * len(ROUTE) for _ in range(3)]
        rec_nb = [np.full(len(ROUTE), math.nan) for _ in range(3)]
        outs = []
        for i, nav in enumerate(track):
            if i == 60:              # a new time base: the outlier filter, dt and the reference model start over
                gs_py, gs_nb = gs_py._replace(started=False), gs_nb._replace(started=False)
            flat = nav[4] == 0.0 and nav[5] == 0.0
            gs_py, out_py = K_py.guidance_step(g.params, gs_py, nav, flat, *rec_py)
            gs_nb, out_nb = K_nb.guidance_step(gp_nb, gs_nb, nav, flat, *rec_nb)
            _same(out_nb, out_py)
            outs.append(out_py)
        for a, b in zip(gs_nb, gs_py):
            _same(a, b)
        for a, b in zip(rec_nb, rec_py):
            _same(a, b)
        runs.append((outs, gs_py, rec_py))
    gb = LOSGuidance(**make, n=3)
    gs, rec = gb.state, (gb.arrival_t, gb.miss_d, gb.arrival_d)
    for i in range(len(tracks[0])):
        if i == 60:
            gs = gs._replace(started=False)
        nav = (times[i],) + tuple(np.array([tr[i][j] for tr in tracks]) for j in range(1, 13))
        gs, out = K_np.guidance_step(gb.params, gs, nav, False, *rec)
        for j, (outs, _, _) in enumerate(runs):
            for a, b in zip(out, outs[i]):
                _close(np.asarray(a, dtype=float)[j] if np.ndim(a) else a, b)
    for j, (_, gs_py, rec_py) in enumerate(runs):
        assert int(gs.k[j]) == gs_py.k and bool(gs.complete[j]) == gs_py.complete
        assert int(gs.outliers[j]) == gs_py.outliers and bool(gs.circling[j]) == gs_py.circling
        for a, b in zip(rec, rec_py):
            a, b = np.array([float(v[j]) for v in a]), np.array(b)
            assert np.array_equal(np.isnan(a), np.isnan(b))
            _close(a[~np.isnan(a)], b[~np.isnan(b)])


def _six_model():
    from auv_fsmc.core.models.fossen6dof import Fossen6DOFModel
    from auv_fsmc.core.paths import config_dir
    from auv_fsmc.core.vehicle import load_vehicle
    return Fossen6DOFModel(load_vehicle(config_dir() / "vehicles" / "paper.yaml"))


SIX = _six_model()
six_state = st.tuples(*[st.floats(-20.0, 20.0)] * 3, *[st.floats(-0.6, 0.6)] * 2, st.floats(-3.2, 3.2),
                      *[st.floats(-2.5, 2.5)] * 3, *[st.floats(-1.0, 1.0)] * 3)


@settings(max_examples=150, deadline=None)
@given(x=six_state, tau=wrench, vc=st.tuples(*[st.floats(-0.5, 0.5)] * 3), force=wrench)
def test_the_six_dof_kernels_agree_on_python_and_numba(x, tau, vc, force):
    """Eq. 1-2 and both stiffness bounds, bit for bit; the tight bound also against its matrix
    form |M^-1 (sum_k nu_k G_k + D + lift)|_inf with numpy (1e-12)."""
    py, nb = kernels.load("python", "six"), kernels.load("numba", "six")
    p = SIX.coefficients
    arr = lambda c: np.array(c, dtype=float)    # noqa: E731
    pn = tuple(arr(c) for c in p[:3]) + p[3:9] + (arr(p[9]), arr(p[10]))
    d = (1.0, -2.0, 3.0, 0.1, -0.2, 0.3)
    _same(nb.six_rates(x, tau, d, vc, pn), py.six_rates(x, tau, d, vc, p))
    force = tuple(abs(f) for f in force)
    _same(nb.six_stiffness(x, vc, force, pn), py.six_stiffness(x, vc, force, p))
    tight = py.six_stiffness_tight(x, vc, force, p)
    _same(nb.six_stiffness_tight(x, vc, force, pn), tight)
    c = sum(map(abs, vc))
    nu = np.array([math.copysign(py.reach(n, f, dq, dl), n) for n, f, dq, dl in zip(x[6:], force, p[4], p[3])])
    speeds = np.abs(nu) + np.array([c, c, c, 0.0, 0.0, 0.0])
    J = np.tensordot(nu, arr(p[9]), axes=1) + np.diag(arr(p[3]) + 2.0 * arr(p[4]) * speeds) \
        + speeds[:3].max() * arr(p[10])
    ref = np.abs(arr(p[2]) @ J).sum(axis=1).max() + p[7]
    assert tight == pytest.approx(ref, rel=1e-12)


def _control_inputs(rng, times, level):
    """Random (nav, reference) pairs at `times` of a vehicle flying about: large errors now and then
    (saturation), rates and attitudes near what the vehicles see."""
    out = []
    for t in times:
        big = 20.0 if rng.random() < 0.1 else 1.0
        att = (0.0, 0.0) if level else tuple(map(float, rng.normal(0.0, 0.1, 2)))
        nav = (t, *map(float, rng.normal(0.0, 5.0, 3)), *att, float(rng.uniform(-3.0, 3.0)),
               float(rng.uniform(0.0, 2.0)), *map(float, rng.normal(0.0, 0.1 * big, 5)))
        ref = tuple(map(float, rng.normal(0.0, big, 8)))
        out.append((nav, (ref[0], ref[1], nav[3] + ref[2], ref[3], 1.5 + 0.2 * ref[4], *ref[5:])))
    return out


CONTROL_CASES = [("paper.yaml", {}), ("paper_6dof_current.yaml", {"roll.setpoint": 0.05}),
                 ("remus_survey.yaml", {}), ("remus_survey.yaml", {"water.surge": "water"}),
                 ("remus_survey.yaml", {"damping_feedforward": "reference", "water.observer": False})]


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), mode=st.sampled_from(MODES), case=st.sampled_from(range(len(CONTROL_CASES))),
       level=st.booleans())
def test_a_control_step_agrees_on_all_three_bindings(seed, mode, case, level):
    """kernels/controller.py's control_step (the objects', the nodes' and the compiled loop's one control update)
    over random odometry and references: the paper vehicle, the 6-DOF hull with roll and pitch stabilised, the
    REMUS through pitch with its fins' limits, gain schedule and current observer. numba equals python bit for
    bit; a batch of three in numpy (the paper vehicle: the batch has no observer nor fins) equals each
    vehicle's python run to TOL."""
    from auv_fsmc.core.batch import stack_configs
    from auv_fsmc.core.control import SlidingModeController
    from auv_fsmc.core.control import numba_args
    from auv_fsmc.core.ops import ArrayOps
    from auv_fsmc.core.paths import config_dir
    from auv_fsmc.core.scenario import Scenario
    name, over = CONTROL_CASES[case]
    sc = Scenario.from_params_file(config_dir() / name, {"fsmc_controller": {"mode": mode, **over}})
    c = sc.build()[2]
    rng = np.random.default_rng(seed)
    K_py, K_nb, K_np = (kernels.load(b) for b in ("python", "numba", "numpy"))
    times = np.cumsum(np.where(rng.random(80) < 0.05, 0.0, 0.1)).tolist()    # with pauses (dt 0)
    runs = []
    for _ in range(3 if name == "paper.yaml" else 1):
        inputs = _control_inputs(rng, times, level and name != "paper.yaml")
        c.reset()
        cp_nb, cs_nb = numba_args(c.params, c.state)
        cs_py = c.state
        outs = []
        for nav, ref in inputs:
            flat = nav[4] == 0.0 and nav[5] == 0.0
            cs_py, tau_py, out_py = K_py.control_step(c.params, cs_py, nav, flat, *ref)
            cs_nb, tau_nb, out_nb = K_nb.control_step(cp_nb, cs_nb, nav, flat, *ref)
            _same(tau_nb, tau_py)
            _same(out_nb, out_py)
            outs.append((tau_py, out_py))
        for a, b in zip(cs_nb, cs_py):
            _same(a, b) if not isinstance(b, tuple) or not hasattr(b, "_fields") else _same(tuple(a), tuple(b))
        runs.append((inputs, outs))
    if name != "paper.yaml":
        return
    cb = SlidingModeController(stack_configs([c.cfg] * 3), xp=ArrayOps)
    cs = cb.state
    for i in range(len(runs[0][0])):
        nav = (runs[0][0][i][0][0],) + tuple(np.array([r[0][i][0][j] for r in runs]) for j in range(1, 13))
        ref = tuple(np.array([r[0][i][1][j] for r in runs]) for j in range(8))
        cs, tau, out = K_np.control_step(cb.params, cs, nav, False, *ref)
        for j, (_, outs) in enumerate(runs):
            _close([_of(v, j) for v in tau], outs[i][0])
            _close([[_of(v, j) for v in row] for row in out], outs[i][1])



@pytest.mark.parametrize("case", range(len(CONTROL_CASES)))
def test_a_controller_object_on_the_numba_binding_steps_as_on_cpython(case):
    """SlidingModeController(binding="numba") (the controller node's, with numba installed) steps on flat
    buffers (core/control.py's FlatControlStep, kernels/flat.py): every output and the whole state after a run
    equal the CPython object's, bit for bit, a step refused as non-finite leaving the state as it was."""
    from auv_fsmc.core.control import NonFiniteLaw, SlidingModeController
    from auv_fsmc.core.guidance import Reference
    from auv_fsmc.core.nav import NavState
    from auv_fsmc.core.paths import config_dir
    from auv_fsmc.core.scenario import Scenario
    name, over = CONTROL_CASES[case]
    cfg = Scenario.from_params_file(config_dir() / name, {"fsmc_controller": over}).build()[2].cfg
    py, nb = SlidingModeController(cfg), SlidingModeController(cfg, binding="numba")
    rng = np.random.default_rng(case)
    for nav, ref in _control_inputs(rng, (0.1 * np.arange(40)).tolist(), False):
        psi_d, r_d, z_d, z_dot_d, u_d, r_dot_d, z_ddot_d, u_dot_d = ref
        r = Reference(nav[0], psi_d=psi_d, r_d=r_d, z_d=z_d, z_dot_d=z_dot_d, u_d=u_d, r_dot_d=r_dot_d,
                      z_ddot_d=z_ddot_d, u_dot_d=u_dot_d)
        out = []
        for c in (py, nb):
            try:
                out.append(c.step(NavState(*nav), r))
            except NonFiniteLaw:        # random inputs: the water speed's law can go non-finite; both refuse
                out.append(None)
        a, b = out
        assert (a is None) == (b is None)
        assert a is None or (a.tau == b.tau and a.dofs == b.dofs)
        assert py.state == nb.state


def test_the_nodes_step_on_cpython_unless_the_environment_says_numba(monkeypatch):
    """kernels.message_name: auto and python give python; numba gives numba where installed; a typo is refused
    with the allowed values."""
    for value, want in (("auto", "python"), ("", "python"), ("python", "python"), (" Numba ", "numba")):
        monkeypatch.setenv(kernels.ENV, value)
        if want == "numba" and not kernels.numba_available():
            with pytest.raises(kernels.KernelChoiceError):
                kernels.message_name()
            continue
        assert kernels.message_name() == want, value
    monkeypatch.setenv(kernels.ENV, "numbaa")
    with pytest.raises(kernels.KernelChoiceError, match="'auto', 'python' or 'numba'"):
        kernels.message_name()


def test_a_numba_controller_takes_new_gains_and_a_given_state_as_the_cpython_one():
    """The flat buffers follow the object: gains changed at run time (cfg, as the node's parameter callback sets
    them) and a state set from outside (fastloop writes a compiled run's back) are what the next steps use."""
    import dataclasses

    from auv_fsmc.core.control import SlidingModeController
    from auv_fsmc.core.guidance import Reference
    from auv_fsmc.core.nav import NavState
    from auv_fsmc.core.scenario import Scenario
    cfg = Scenario.from_params_file().build()[2].cfg
    py, nb = SlidingModeController(cfg), SlidingModeController(cfg, binding="numba")
    inputs = [(NavState(0.1 * k, 0.3 * k, 0.0, 1.5, 0.0, 0.0, 0.05 * k, 0.8, 0.01, 0.0, 0.0, 0.0, 0.02),
               Reference(0.1 * k, 0.2, 0.0, 2.0, 0.0, 1.0)) for k in range(30)]
    for nav, ref in inputs[:10]:
        assert py.step(nav, ref) == nb.step(nav, ref)
    gains = {d: dataclasses.replace(g, k=3.0 * g.k, lam=0.5 * g.lam) for d, g in cfg.gains.items()}
    for c in (py, nb):
        c.cfg = dataclasses.replace(cfg, gains=gains)
    moved = []
    for nav, ref in inputs[10:20]:
        a, b = py.step(nav, ref), nb.step(nav, ref)
        assert a == b
        moved.append(a.tau)
    fresh = SlidingModeController(cfg, binding="numba")       # the old gains, the same state: another command
    fresh.state = py.state
    assert fresh.state == py.state
    nav, ref = inputs[20]
    assert fresh.step(nav, ref).tau != py.step(nav, ref).tau
    nb.state = fresh.state = py.state
    for nav, ref in inputs[21:]:
        assert py.step(nav, ref) == nb.step(nav, ref)
    assert py.state == nb.state


def _of(v, j):
    """Vehicle j's value of a batch quantity (an array (N,), or a float all vehicles share)."""
    return float(np.broadcast_to(np.asarray(v, dtype=float), (3,))[j])
