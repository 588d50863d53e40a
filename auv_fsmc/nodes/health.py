"""Each node's health on `diagnostics` (diagnostic_msgs/DiagnosticArray, the ROS standard):
level, a one-line message and the fault counters, once a second and at every change of level."""
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock as RosClock
from rclpy.clock import ClockType

OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR


class Health:
    def __init__(self, node, counters):
        self.node, self.counters = node, counters
        self.level, self.message = OK, "ok"
        self.pub = node.create_publisher(DiagnosticArray, "diagnostics", 10)
        self.node.create_timer(1.0, self.publish, clock=RosClock(clock_type=ClockType.STEADY_TIME))

    def reject(self, counter, what, why):
        """An input that must not be used: count it, warn (throttled), report WARN."""
        self.counters[counter] += 1
        self.node.get_logger().warn(f"{what} rejected: {why}", throttle_duration_sec=2.0)
        self.set(WARN, f"{what} rejected: {why}")

    def set(self, level, message):
        changed = level != self.level
        self.level, self.message = level, message
        if changed:
            self.publish()

    def publish(self):
        st = DiagnosticStatus(level=self.level, name=self.node.get_fully_qualified_name(), message=self.message,
                              hardware_id="auv_fsmc")
        st.values = [KeyValue(key=k, value=str(v)) for k, v in self.counters.items()]
        arr = DiagnosticArray(status=[st])
        arr.header.stamp = self.node.get_clock().now().to_msg()
        self.pub.publish(arr)
