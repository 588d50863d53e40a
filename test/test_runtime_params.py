"""Controller gains change at run time: bad values are rejected with a reason, good ones apply at the next step."""
import pytest

pytest.importorskip("rclpy", exc_type=ImportError)
from rclpy.parameter import Parameter  # noqa: E402

from auv_fsmc.core.paths import config_dir  # noqa: E402
from auv_fsmc.apps.mission_runner import Mission  # noqa: E402

pytestmark = pytest.mark.ros


def test_gain_updates_are_validated_and_applied_at_the_next_step(ros):
    m = Mission(config_dir() / "paper.yaml", {"plant_sim": {"t_max": 20.0}}, context=ros.context)
    try:
        c = m.controller
        bad = c.set_parameters([Parameter("heave.k", value=-5.0)])[0]   # outside the descriptor's range
        assert not bad.successful and "heave.k" in bad.reason and "-5.0" in bad.reason
        bad = c.set_parameters([Parameter("heave.k", value=0.0)])[0]    # in range, but k must be > 0
        assert not bad.successful and "heave.k = 0.0 is not allowed: must be > 0" in bad.reason
        ro = c.set_parameters([Parameter("vehicle_file", value="x.yaml")])[0]
        assert not ro.successful                             # read-only: makes no sense mid-run
        ok = c.set_parameters([Parameter("heave.k", value=12.0), Parameter("mode", value="smc_tanh")])
        assert all(r.successful for r in ok)
        assert c.ctrl.cfg.gains["heave"].k == 30.0           # not yet: applied at the next step
        m.run(wall_limit=30.0)
        assert c.ctrl.cfg.gains["heave"].k == 12.0 and c.ctrl.cfg.mode == "smc_tanh"
        assert c.get_parameter("heave.k").value == 12.0
    finally:
        m.destroy()


def test_parameters_have_descriptors_with_ranges(ros):
    m = Mission(config_dir() / "paper.yaml", context=ros.context)
    try:
        d = m.plant.describe_parameters(["dt", "model"])
        assert d[0].read_only and d[0].floating_point_range[0].to_value == 1.0 and "RK4" in d[0].description
        assert "one of ['paper', 'fossen6dof']" in d[1].additional_constraints
        g = m.controller.describe_parameters(["yaw.k"])[0]
        assert not g.read_only and g.floating_point_range[0].from_value == 0.0
    finally:
        m.destroy()
