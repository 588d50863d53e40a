"""Each node's health on `diagnostics` (diagnostic_msgs/DiagnosticArray, the ROS standard):
level, a one-line message and the fault counters, once a second and at every change of level.

Which second: with use_sim_time, once per second of the data the node handles (the stamps of
the odometry, steps or commands it takes: `stamp()`), stamped with that data's time, so a
lock-step run publishes the same diagnostics however fast the machine is, and none while sim
time stands still (as diagnostic_updater's sim-clock timer). Without sim time, once a second of
the steady clock, stamped with the node's clock. The graph checks (a second odometry publisher,
QoS mismatches) run on the steady clock in both cases; they change what is published only when
the graph changes.

Besides the level the node sets (tracking, a rejected input, ...), a QoS mismatch on one of the
node's inputs (nodes/inputs.py: a publisher its subscription cannot match) is reported at ERROR,
whatever the node's own level, until it is gone."""
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock as RosClock
from rclpy.clock import ClockType

from .runtime import publish

OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR


class Health:
    def __init__(self, node, counters, single_publisher=(), inputs=()):
        """single_publisher: the topics that must have one publisher only (odometry, commands,
        references): more is reported as ERROR once a second (two simulators, a simulator beside
        a vehicle driver, a second thruster_cmd source), counted as `<topic>_publishers`.
        inputs: the node's nodes.inputs.Input subscriptions, adapted and checked once a second."""
        self.node, self.counters = node, counters
        self.level, self.message = OK, "ok"
        self.single = (single_publisher,) if isinstance(single_publisher, str) else tuple(single_publisher)
        self.inputs = list(inputs)
        self.qos_problem = None
        if self.inputs:
            self.counters.setdefault("qos_mismatch", "")
        self.pub = node.create_publisher(DiagnosticArray, "diagnostics", 10)
        self.sim_time = bool(node.get_parameter("use_sim_time").value)
        self._data_ns = None      # the latest stamp handled (sim time: the clock diagnostics follow)
        self._second = None       # the whole second of the data time last published
        self.node.create_timer(1.0, self._tick, clock=RosClock(clock_type=ClockType.STEADY_TIME))

    def stamp(self, ns):
        """The node handled data stamped ns: with sim time, publish once per whole second of it."""
        if self._data_ns is None:
            self._check_graph()          # the counters hold the graph's state from the first step on
        self._data_ns = ns
        if self.sim_time:
            sec = ns // 1_000_000_000
            if sec != self._second:
                self._second = sec
                self.publish()

    def _tick(self):
        self._check_graph()
        if not self.sim_time:
            self.publish()

    def _check_graph(self):
        self.check_inputs()
        for name in self.single:
            topic = self.node.resolve_topic_name(name)
            n = self.node.count_publishers(topic)
            self.counters[f"{name.replace('/', '_')}_publishers"] = n
            if n > 1:
                self.node.get_logger().error(f"{n} publishers on {topic}: only one source of {name} may run",
                                             throttle_duration_sec=5.0)
                self.set(ERROR, f"{n} publishers on {topic}")

    def check_inputs(self):
        """Adapt every input to its publishers; a mismatch left over is an ERROR (logged once per change)."""
        problems = [p for p in (i.adapt() for i in self.inputs) if p]
        problem = "; ".join(problems) or None
        if problem != self.qos_problem:
            if problem:
                self.node.get_logger().error(problem)
            self.qos_problem = problem
            self.counters["qos_mismatch"] = problem or ""
            self.publish()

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
        level, message = self.level, self.message
        if self.qos_problem:
            level, message = ERROR, f"{self.qos_problem}; {message}"
        st = DiagnosticStatus(level=level, name=self.node.get_fully_qualified_name(), message=message,
                              hardware_id="auv_fsmc")
        st.values = [KeyValue(key=k, value=str(v)) for k, v in self.counters.items()]
        arr = DiagnosticArray(status=[st])
        if self.sim_time and self._data_ns is not None:
            arr.header.stamp.sec, arr.header.stamp.nanosec = divmod(self._data_ns, 1_000_000_000)
        else:
            arr.header.stamp = self.node.get_clock().now().to_msg()
        publish(self.node, self.pub, arr)
