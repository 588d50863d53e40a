"""core/fastloop.py: a whole mission in one kernel call flies exactly what the objects' loop
flies (core/simulator.py's closed_loop), on the python and the numba binding, wherever it
applies, and gives way to the objects wherever it does not."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_fsmc.core import fastloop, kernels
from auv_fsmc.core.control import MODES
from auv_fsmc.core.disturbances import STILL_WATER
from auv_fsmc.core.kernels.loop import PlantState
from auv_fsmc.core.paths import config_dir
from auv_fsmc.core.plant import PlantDiverged
from auv_fsmc.core.scenario import Scenario
from auv_fsmc.core.simulator import simulate
from auv_fsmc.study import campaign, scenarios


numba = pytest.importorskip("numba", reason="the fast extra (numba) is not installed: `make test` installs it")
FIELDS = ("nav", "nav_true", "ref", "tau", "error", "s", "d_hat", "B", "saturated")
RECORD = ("arrivals", "misses", "complete", "outliers", "circling", "arrival_distances", "effort_columns")


def same(a, b):
    """Bit for bit: every log and every entry of the route's record."""
    for f in FIELDS:
        assert np.array_equal(getattr(a, f), getattr(b, f)), f
    for f in RECORD:
        assert getattr(a, f) == getattr(b, f), f


@pytest.fixture(params=["python", "numba"])
def binding(request, monkeypatch):
    monkeypatch.setenv(kernels.ENV, request.param)
    return request.param


def paper_scenarios():
    """Every scenario of the study that the compiled loop flies: the paper model (the reference
    model and route profile, raw LOS, ILOS in a current, the lawnmower, tripled disturbances,
    mismatch) and the 6-DOF model of the same hull; not the REMUS (fins and a propeller)."""
    _, study = scenarios.load()
    out = [(s.name, s) for s in study if s.runner == "core" and fastloop.applies(*s.scenario("fsmc").build())]
    names = {n for n, _ in out}
    assert len(out) >= 7 and "six_dof" in names and not any(n.startswith("remus") for n in names)
    return out


@pytest.mark.parametrize("mode", MODES)
def test_every_paper_study_scenario_flies_the_objects_mission(binding, mode):
    for name, s in paper_scenarios():
        sc = s.scenario(mode)
        objs = sc.build()
        assert fastloop.applies(*objs), name
        fast = simulate(sc, objects=objs)
        slow_objs = sc.build()
        slow = simulate(sc, objects=slow_objs, fast=False)
        same(fast, slow)
        assert objs[0].state == slow_objs[0].state      # the plant's: time, x, the current, the counters
        assert objs[2].state == slow_objs[2].state      # the controller's whole state: weights, memory, outputs


@pytest.mark.parametrize("mode", MODES)
def test_the_controller_options_fly_the_objects_mission(binding, mode):
    """The 6-DOF hull in a current with its current observer, depth through pitch, the drag feed-forward on the
    reference and the gains scheduled with the speed: the compiled loop's controller is the objects' step, so
    it flies the same mission."""
    sc = Scenario.from_params_file(config_dir() / "paper_6dof_current.yaml", {"fsmc_controller": {
        "mode": mode, "depth_control": "pitch", "damping_feedforward": "reference", "gain_speed": 1.0}})
    objs, slow_objs = sc.build(), sc.build()
    assert fastloop.applies(*objs) and objs[2].cfg.depth_control == "pitch" and objs[2].cfg.observer is not None
    fast, slow = simulate(sc, objects=objs), simulate(sc, objects=slow_objs, fast=False)
    same(fast, slow)
    assert objs[2].state == slow_objs[2].state and len(fast.t) > 100


def test_the_route_checks_fly_the_objects_mission(binding):
    sc = Scenario.from_params_file(config_dir() / "route_checks.yaml")
    same(simulate(sc), simulate(sc, fast=False))


@settings(max_examples=12, deadline=None)
@given(index=st.integers(0, 10_000), mode=st.sampled_from(MODES), model=st.sampled_from(["paper", "fossen6dof"]))
def test_campaign_draws_fly_the_objects_mission(index, mode, model):
    """Odometry noise (so roll and pitch are stabilised), a Gauss-Markov current, mismatch and
    offsets, on both models (the 6-DOF's current makes the plant ask its tight stiffness bound):
    each run of the compiled binding equals the objects' run."""
    sc = campaign.scenario(None, 7, index, mode, {"plant_sim": {"model": model}})
    p, g, c = objs = sc.build()
    assert fastloop.applies(*objs)
    slow_objs = sc.build()
    same(simulate(sc, objects=objs), simulate(sc, objects=slow_objs, fast=False))
    assert p.state == slow_objs[0].state and p.current.velocity != p.current.mean    # the current has moved


ACTUATED = {       # vehicles behind the thruster allocator: (params file, overrides)
    "remus_disturbed": ("remus_survey_disturbed.yaml", {}),
    "remus_from_rest_in_a_current": ("remus_survey.yaml", {     # the study's: from rest, observer, 2 m/s
        "los_guidance": {"waypoints": [0.0, 0.0, 3.0, 80.0, 0.0, 10.0, 80.0, 30.0, 10.0, 0.0, 30.0, 3.0],
                         "cruise_speed": 2.0, "acceptance_radius": 5.0, "ilos_sigma": 0.3},
        "plant_sim": {"current_ned": [-0.212, 0.212, 0.0], "initial_velocity": [0.0] * 6}}),
    "paper_on_thrusters": (None, {"plant_sim": {"actuation": "thrusters"}}),
}
ACTUATOR_FIELDS = ("thrust_cmd", "fin_cmd", "fin_angle", "tau_achieved")


def fly_both(sc, monkeypatch):
    """(compiled SimResult, objects' SimResult, the compiled run's objects and allocator, the objects' own)."""
    import auv_fsmc.core.simulator as simulator
    made, make = [], simulator.make_allocator
    monkeypatch.setattr(simulator, "make_allocator", lambda p: made.append(make(p)) or made[-1])
    objs, slow_objs = sc.build(), sc.build()
    fast, slow = simulate(sc, objects=objs), simulate(sc, objects=slow_objs, fast=False)
    return fast, slow, objs, slow_objs, made


def same_actuated(fast, slow, objs, slow_objs, allocators):
    same(fast, slow)
    for f in ACTUATOR_FIELDS:
        a, b = getattr(fast, f), getattr(slow, f)
        assert (a is None and b is None) or np.array_equal(a, b), f
    (p, _, c), (q, _, d) = objs, slow_objs
    assert p.state == q.state and (p.current.velocity is STILL_WATER) == (q.current.velocity is STILL_WATER)
    assert np.array_equal(p.bank.f, q.bank.f) and c.state == d.state
    if q.fin_bank is not None:
        assert np.array_equal(p.fin_bank.delta, q.fin_bank.delta) and p._delta == q._delta
    assert allocators[0].saturated == allocators[1].saturated


@pytest.mark.parametrize("vehicle,mode,kernel", [(v, m, "numba") for v in ACTUATED for m in MODES]
                         + [(v, "fsmc", "python") for v in ACTUATED])
def test_the_vehicles_on_thrusters_and_fins_fly_the_objects_mission(vehicle, mode, kernel, monkeypatch):
    """Behind the allocator (thrusters, and fins whose angles enter the model's lift): the REMUS's disturbed
    survey, its survey from rest in a current with the water observer, the paper vehicle on its four thrusters.
    The compiled loop allocates, steps the thruster and fin banks and the plant as the objects do (the same
    kernels), so the two runs are one: every log, the commands, the fins' angles, the wrench made, the banks'
    states and the allocator's count of saturated allocations."""
    monkeypatch.setenv(kernels.ENV, kernel)
    name, overrides = ACTUATED[vehicle]
    sc = Scenario.from_params_file(config_dir() / name if name else None,
                                   {**overrides, "fsmc_controller": {"mode": mode}})
    fast, slow, objs, slow_objs, allocators = fly_both(sc, monkeypatch)
    assert fastloop.applies(*sc.build(), allocators[0]) and len(fast.t) > 500 and fast.thrust_cmd is not None
    same_actuated(fast, slow, objs, slow_objs, allocators)
    assert (fast.fin_cmd is not None) == vehicle.startswith("remus")


@pytest.mark.parametrize("index", [3, 11])
def test_remus_campaign_draws_fly_the_objects_mission(index, monkeypatch):
    """The REMUS campaign's draws (odometry noise, a Gauss-Markov current, mismatch, offsets) compiled and as
    objects: one run."""
    sc = campaign.scenario(config_dir() / "remus_survey_disturbed.yaml", 1, index, "fsmc")
    assert sc.plant["noise_position"] > 0.0 and sc.plant["current_sigma"] > 0.0
    same_actuated(*fly_both(sc, monkeypatch))


def test_where_it_does_not_apply_the_objects_fly():
    """A vehicle with thrusters but no allocator, or one for other actuators, or a layout whose fins are
    redundant with other actuators; a plant whose measure was replaced, a guidance already used, a plant
    already stepped."""
    from auv_fsmc.core.scenario import make_allocator
    remus = Scenario.from_params_file(config_dir() / "remus_survey.yaml")
    assert not fastloop.applies(*remus.build())
    alloc = make_allocator(remus.allocator)
    assert fastloop.applies(*remus.build(), alloc)
    redundant = make_allocator(remus.allocator)
    redundant.params = redundant.params._replace(redundant=True)
    assert not fastloop.applies(*remus.build(), redundant)
    propeller_only = make_allocator({**remus.allocator, "actuation": "thrusters"})
    assert not fastloop.applies(*remus.build(), propeller_only)
    sc = Scenario.from_params_file()
    p, g, c = sc.build()
    p.measure = p.measure
    assert not fastloop.applies(p, g, c)
    p, g, c = sc.build()
    g.update(p.measure())
    assert not fastloop.applies(p, g, c)
    p, g, c = sc.build()
    p.step((0.0,) * 6)
    assert not fastloop.applies(p, g, c)


@pytest.mark.parametrize("touch", ["noise", "current", "fins"])
def test_a_plant_whose_streams_or_fins_were_touched_is_flown_by_the_objects(touch):
    """A plant is fresh (Plant.fresh) only as made: its noise's or current's generator drawn from (the compiled
    run draws its rows from where the generator is, and the objects' stream would start from its block), or its
    fins' angles set, and the objects fly it."""
    from auv_fsmc.core.scenario import make_allocator
    sc = campaign.scenario(config_dir() / "remus_survey_disturbed.yaml", 1, 3, "fsmc")
    p, g, c = sc.build()
    alloc = make_allocator(sc.allocator)
    assert p.fresh and fastloop.applies(p, g, c, alloc)
    if touch == "noise":
        p.noise.apply(p.true_nav())
        assert p.noise.drawn
    elif touch == "current":
        p.current.advance(p.dt)
        assert p.current.drawn
    else:
        p.actuation = p.actuation._replace(delta_mean=np.full(len(p.fin_bank.fins), 0.1))
    assert not p.fresh and not fastloop.applies(p, g, c, alloc)


def test_a_plant_takes_the_state_it_reports():
    """Plant.state: a PlantState of the plant's own time, state, current and counters, and set, the plant's."""
    p = Scenario.from_params_file(config_dir() / "paper_6dof_current.yaml").build()[0]
    for _ in range(3):
        p.step((10.0, 0.0, 5.0, 0.0, 0.0, 1.0))
    ps = p.state
    assert (ps.t0, ps.k, ps.t, ps.x, ps.vc) == (p.t0, 3, p.t, tuple(p.x), tuple(p.current.velocity))
    q = Scenario.from_params_file(config_dir() / "paper_6dof_current.yaml").build()[0]
    q.state = ps
    assert q.state == ps and q.step((1.0,) * 6) == p.step((1.0,) * 6)
    moved = PlantState(1.0, 2, 1.2, ps.x, (0.1, 0.2, 0.0), False, 5, 7)
    q.state = moved
    assert q.state == moved and (q.t0, q.k, q.t, q.clipped, q.substeps) == (1.0, 2, 1.2, 5, 7)
    q.state = moved._replace(vc=(0.0, 0.0, 0.0), still=True)
    assert q.current.velocity is STILL_WATER


def test_a_plant_on_thrusters_and_fins_takes_the_actuation_state_it_reports():
    """Plant.actuation: the banks' thrusts, fin angles and the fins' mean over the last step as copies (the
    compiled loop writes into them in place), and set, the banks'."""
    p = Scenario.from_params_file(config_dir() / "remus_survey.yaml").build()[0]
    m, k = len(p.bank.thrusters), len(p.fin_bank.fins)
    p.step_thrust((20.0,) * m + (0.1,) * k)
    a = p.actuation
    assert a.f.tolist() == p.bank.f.tolist() and a.delta.tolist() == p.fin_bank.delta.tolist()
    assert tuple(a.delta_mean) == p._delta and a.saturated == 0
    a.f[0], a.delta[0], a.delta_mean[0] = 99.0, 0.3, 0.2
    assert p.bank.f[0] != 99.0 and p.fin_bank.delta[0] != 0.3 and p._delta[0] != 0.2
    q = Scenario.from_params_file(config_dir() / "remus_survey.yaml").build()[0]
    q.actuation = a
    assert q.bank.f.tolist() == a.f.tolist() and q.fin_bank.delta.tolist() == a.delta.tolist()
    assert q._delta == tuple(a.delta_mean)


def test_a_run_that_diverges_falls_back_to_the_objects_which_raise(binding):
    """A state no step can integrate: the kernel reports it, the random streams are put back,
    and the objects raise PlantDiverged as they always did."""
    sc = campaign.scenario(None, 1, 0, "fsmc")
    p, g, c = sc.build()
    fresh_noise = p.noise.rng.bit_generator.state
    p.x = p.x[:4] + (1e200,) + p.x[5:]
    assert fastloop.run(p, g, c, 100) is None
    assert p.noise.rng.bit_generator.state == fresh_noise and p.k == 0
    with pytest.raises(PlantDiverged):
        simulate(sc, objects=(p, g, c))


def test_the_numba_loop_is_cached_on_disk():
    """numba refuses to cache a kernel that takes a function as a value or uses dynamic globals,
    and then compiles it for 5-10 s at every start: the compiled loop's cache entry exists."""
    from pathlib import Path
    K = kernels.load("numba")
    simulate(Scenario.from_params_file())
    assert K.mission_loop.signatures
    cache = Path(K.mission_loop.stats.cache_path)
    assert list(cache.glob("loop.mission_loop-*.nbi")) and list(cache.glob("loop.mission_loop-*.nbc"))
