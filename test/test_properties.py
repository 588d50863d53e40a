"""No NaN or inf from guidance or controller for any finite state in a wide envelope."""
import math

from hypothesis import given, settings
from hypothesis import strategies as st

from auv_fsmc.core.control import MODES, SlidingModeController
from auv_fsmc.core.guidance import LOSGuidance, Reference
from auv_fsmc.core.nav import NavState
from auv_fsmc.core.params import PAPER_WAYPOINTS
from auv_fsmc.core.scenario import Scenario, controller_config

SC = Scenario.defaults()
pos = st.floats(-1e5, 1e5)
ang = st.floats(-1e3, 1e3)
vel = st.floats(-50.0, 50.0)
navs = st.builds(NavState, st.floats(0, 1e6), pos, pos, pos, st.floats(-1.5, 1.5), st.floats(-1.5, 1.5), ang,
                 vel, vel, vel, vel, vel, vel)


@given(st.lists(navs, min_size=1, max_size=5))
@settings(max_examples=300, deadline=None)
def test_guidance_output_is_finite(seq):
    g = LOSGuidance([PAPER_WAYPOINTS[i:i + 3] for i in range(0, 18, 3)])
    for nav in sorted(seq, key=lambda n: n.t):
        ref = g.update(nav)
        assert all(math.isfinite(v) for v in (ref.psi_d, ref.r_d, ref.z_d, ref.z_dot_d, ref.u_d, ref.x_aim,
                                              ref.y_aim, ref.cross_track, ref.along_track))
        assert -math.pi <= ref.psi_d < math.pi


refs = st.builds(Reference, st.just(0.0), ang, vel, pos, vel, st.floats(0, 20), pos, pos, vel, vel, vel,
                 st.integers(0, 10), pos, pos, st.booleans())


@given(st.sampled_from(MODES), st.lists(st.tuples(navs, refs), min_size=1, max_size=5))
@settings(max_examples=300, deadline=None)
def test_controller_output_is_finite_and_within_limits(mode, seq):
    c = SlidingModeController(controller_config(dict(SC.controller, mode=mode)))
    for nav, ref in seq:
        out = c.step(nav, ref)
        assert all(math.isfinite(v) for v in out.tau)
        for dof, st_ in out.dofs.items():
            assert abs(st_.tau) <= SC.controller[f"{dof}.tau_max"]
            assert all(math.isfinite(b) for b in st_.B) and math.isfinite(st_.s) and math.isfinite(st_.d_hat)
