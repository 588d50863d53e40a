"""The autopilot helper: reference message -> compass heading, depth, speed."""
import math

import pytest

from auv_fsmc.core.guidance import Reference
from auv_fsmc.wire.setpoints import autopilot_setpoints


@pytest.mark.parametrize("psi_d,deg", [(0.0, 0.0), (math.pi / 2, 90.0), (-math.pi / 2, 270.0), (-math.pi, 180.0)])
def test_compass_heading(psi_d, deg):
    sp = autopilot_setpoints(Reference(0.0, psi_d, 0.0, 3.0, 0.0, 1.2))
    assert sp.heading_deg == pytest.approx(deg) and sp.depth_m == 3.0 and sp.speed_mps == 1.2
    assert 0.0 <= sp.heading_rad < 2 * math.pi


def test_from_the_wire_message():
    pytest.importorskip("nav_msgs", exc_type=ImportError)
    from nav_msgs.msg import Odometry

    from auv_fsmc.wire.setpoints import setpoints_from_reference_msg
    from auv_fsmc.wire.messages import fill_reference
    msg = fill_reference(Odometry(), Reference(0.0, math.radians(135.0), 0.0, 4.5, 0.0, 0.8, 1.0, 2.0),
                         0, "world", "base_link")
    # on the wire: ENU yaw of heading 135 deg (south-east) is -45 deg, depth is -z
    assert msg.pose.pose.position.z == -4.5
    sp = setpoints_from_reference_msg(msg)
    assert sp.heading_deg == pytest.approx(135.0) and sp.depth_m == pytest.approx(4.5)
    assert sp.speed_mps == pytest.approx(0.8)
