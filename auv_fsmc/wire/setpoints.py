"""Set-points for a vehicle with its own autopilot, from the LOS reference.

Such autopilots take a compass heading (NED: from north, clockwise), a depth (down) and a
speed, rather than a wrench. `autopilot_setpoints` turns a core Reference into them; the
wire helper `auv_fsmc.wire.messages.reference_from_msg` gets the Reference from the
guidance/reference message.
"""
import math
from dataclasses import dataclass


@dataclass(frozen=True)
class AutopilotSetpoints:
    heading_rad: float   # NED compass heading in [0, 2 pi)
    heading_deg: float   # the same in degrees, [0, 360)
    depth_m: float       # positive down
    speed_mps: float     # surge speed through the water


def autopilot_setpoints(ref):
    h = ref.psi_d % (2.0 * math.pi)
    deg = math.degrees(h) % 360.0
    return AutopilotSetpoints(h, deg, ref.z_d, ref.u_d)


def setpoints_from_reference_msg(msg):
    """guidance/reference (nav_msgs/Odometry) -> AutopilotSetpoints. Needs the ROS message classes."""
    from .messages import reference_from_msg
    return autopilot_setpoints(reference_from_msg(msg))
