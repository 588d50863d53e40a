"""world -> base_link transforms, and the NED/FRD companion frames, where tf2_msgs exists.

The PyPI ROS wheels have no tf2_msgs, so there this is a no-op; on a full Jazzy install
plant_sim broadcasts on /tf (world -> base_link, from each odometry) and /tf_static
(world -> world_ned and base_link -> base_link_frd, the fixed axis swaps)."""

try:  # pragma: no cover - not importable from the PyPI wheels
    from geometry_msgs.msg import TransformStamped
    from tf2_msgs.msg import TFMessage
except ImportError:  # pragma: no cover
    TFMessage = None


def static_frames(world, body):
    """(parent, child, translation, quaternion xyzw) of the fixed NED/FRD companions.
    world_ned: x north, y east, z down in ENU; base_link_frd: a roll of pi about x of FLU."""
    q_enu_ned = (0.7071067811865476, 0.7071067811865476, 0.0, 0.0)  # ENU <- NED: swap x/y, flip z
    return [(world, f"{world}_ned", (0.0, 0.0, 0.0), q_enu_ned),
            (body, f"{body}_frd", (0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0))]


class TfBroadcaster:
    def __init__(self, node, world, body):
        self.enabled = TFMessage is not None
        if not self.enabled:
            return
        from ..wire import qos  # pragma: no cover
        self.pub = node.create_publisher(TFMessage, "/tf", qos.DATA)
        static = node.create_publisher(TFMessage, "/tf_static", qos.LATCHED)
        msg = TFMessage()
        for parent, child, t, q in static_frames(world, body):
            ts = TransformStamped()
            ts.header.frame_id, ts.child_frame_id = parent, child
            ts.transform.translation.x, ts.transform.translation.y, ts.transform.translation.z = t
            r = ts.transform.rotation
            r.x, r.y, r.z, r.w = q
            msg.transforms.append(ts)
        static.publish(msg)
        self._msg = TFMessage(transforms=[TransformStamped()])

    def send(self, odom):
        if not self.enabled:
            return
        ts = self._msg.transforms[0]  # pragma: no cover
        ts.header = odom.header
        ts.child_frame_id = odom.child_frame_id
        p = odom.pose.pose.position
        ts.transform.translation.x, ts.transform.translation.y, ts.transform.translation.z = p.x, p.y, p.z
        ts.transform.rotation = odom.pose.pose.orientation
        self.pub.publish(self._msg)
