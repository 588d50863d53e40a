"""/clock as a hostile publisher may send it: a negative time must not stop a node.

rclpy's TimeSource turns each /clock message into a Time, which raises ValueError for a negative
time ("Seconds value must not be negative"); the executor re-raises it and the node's process
exits. Every shipped params file sets use_sim_time for `/**`, so any publisher on the domain
could stop every node with one message. guard_clock gives the node's TimeSource a callback that
refuses such a message (counted in `node.clock_rejected`, logged, throttled) and passes every
other one to rclpy's own callback.
"""
from rclpy.time_source import TimeSource

NS = 1_000_000_000


def _usable(clock):
    return clock.sec >= 0 and 0 <= clock.nanosec < NS


def guard_clock(node):
    """Install the guarded /clock callback on `node` (now, and for a later use_sim_time: true)."""
    ts = node._time_source      # rclpy keeps it private; the callback is looked up on the instance
    node.clock_rejected = 0

    def clock_callback(msg):
        c = msg.clock
        if not _usable(c):
            node.clock_rejected += 1
            node.get_logger().warn(f"/clock {c.sec} s {c.nanosec} ns refused: not a time "
                                   f"({node.clock_rejected} so far)", throttle_duration_sec=5.0)
            return
        TimeSource.clock_callback(ts, msg)

    ts.clock_callback = clock_callback
    if ts._clock_sub is not None:        # already subscribed with rclpy's callback: subscribe again
        node.destroy_subscription(ts._clock_sub)
        ts._clock_sub = None
        ts._subscribe_to_clock_topic()
