"""mcap_replay: republish the topics of an MCAP bag with their recorded timing, like `ros2 bag play`.

Plays our files and bags written by other tools (any type whose Python class is installed):
the serialized messages are published as they are, never re-encoded.
"""
import argparse
import sys
import time

import rclpy
import yaml
from rosgraph_msgs.msg import Clock

from . import msgdefs
from .qos_yaml import adapt_offer, load_profiles
from .reader import BagReadError, BagStream


def parse_remaps(items):
    out = {}
    for it in items or []:
        if ":=" not in it:
            raise ValueError(f"remap {it!r} is not of the form from:=to")
        a, b = it.split(":=", 1)
        out[a] = b
    return out


class Player:
    def __init__(self, node, bag, topics=None, remap=None, rate=1.0, start_offset=0.0, clock=False):
        """bag: a read Bag (its messages in memory, in log-time order) or a path, which is
        streamed (a first pass finds the start and the topics, each play a pass over the file,
        in file order: memory does not grow with the bag)."""
        if rate <= 0:
            raise ValueError(f"rate = {rate} is not allowed: must be > 0")
        self.node, self.rate, self.clock = node, float(rate), clock
        remap = remap or {}
        self._keep = set(topics) if topics else None
        if hasattr(bag, "messages"):
            self._source = lambda: bag.messages
            channels, first, self.total = bag.channels, None, None
            for m in bag.messages:
                if self._kept(m.topic):
                    first = m.log_time if first is None else min(first, m.log_time)
        else:
            self._source = lambda: BagStream(bag)
            stream, first, n = BagStream(bag), None, 0
            for m in stream:
                if self._kept(m.topic):
                    first, n = (m.log_time if first is None else min(first, m.log_time)), n + 1
            channels, self.total = stream.channels, (n if not start_offset else None)
        self.t0 = (first or 0) + int(start_offset * 1e9)
        self.pubs = {}
        for topic, (type_name, meta) in channels.items():
            if self._keep is not None and topic not in self._keep:
                continue
            try:
                cls = msgdefs.message_class(type_name)
            except msgdefs.DefinitionNotFound as exc:
                node.get_logger().warn(f"skipping {topic}: {exc}")
                continue
            try:
                profiles = load_profiles(meta.get("offered_qos_profiles", ""))
            except (ValueError, TypeError, AttributeError, yaml.YAMLError) as exc:
                node.get_logger().warn(f"{topic}: unreadable recorded QoS ({exc}); offering rosbag2's default")
                profiles = []
            self.pubs[topic] = node.create_publisher(cls, remap.get(topic, topic), adapt_offer(profiles))
        self.pub_clock = node.create_publisher(Clock, "/clock", 10) if clock else None
        self.sent = 0

    def _kept(self, topic):
        return (self._keep is None or topic in self._keep) and not (self.clock and topic == "/clock")

    @property
    def messages(self):
        """The messages to play, from t0 on, as they come from the bag."""
        return (m for m in self._source() if self._kept(m.topic) and m.log_time >= self.t0 and m.topic in self.pubs)

    def play(self, executor, progress=None):
        """Publish every message at (log_time - t0) / rate after the start; returns the count."""
        start = time.monotonic()
        it = progress(self.messages, self.total) if progress else self.messages
        clk = Clock()
        for m in it:
            due = start + (m.log_time - self.t0) * 1e-9 / self.rate
            while True:
                wait = due - time.monotonic()
                if wait <= 0:
                    break
                executor.spin_once(timeout_sec=min(wait, 0.05))
            if self.pub_clock is not None:
                clk.clock.sec, clk.clock.nanosec = divmod(m.log_time, 1_000_000_000)
                self.pub_clock.publish(clk)
            self.pubs[m.topic].publish(m.data)   # serialized bytes, published raw
            self.sent += 1
            executor.spin_once(timeout_sec=0.0)   # let in-process subscribers keep up
        return self.sent


def main(argv=None):
    ap = argparse.ArgumentParser(prog="mcap_replay", description=__doc__.split("\n\n")[0])
    ap.add_argument("bag", help="MCAP file or bag directory")
    ap.add_argument("--rate", type=float, default=1.0, help="playback speed factor")
    ap.add_argument("--start-offset", type=float, default=0.0, help="skip this many seconds of the log")
    ap.add_argument("--topics", nargs="*", help="only these topics")
    ap.add_argument("--remap", nargs="*", default=[], help="from:=to topic remappings")
    ap.add_argument("--clock", action="store_true", help="publish /clock from the log times")
    ap.add_argument("--loop", action="store_true", help="play again and again")
    ap.add_argument("--pause-at-end", action="store_true", help="keep the publishers alive after playing")
    ap.add_argument("--wait-for-subscribers", type=float, default=1.0,
                    help="seconds to let subscribers connect before playing")
    ap.add_argument("--quiet", action="store_true")
    a, ros_args = ap.parse_known_args(argv)
    from ..nodes.runtime import init_or_explain, make_executor, stray_arguments
    if stray_arguments(ros_args):     # rcl would drop them silently
        ap.error(f"unrecognized arguments: {' '.join(stray_arguments(ros_args))} (ROS arguments go after --ros-args)")
    try:
        remap = parse_remaps(a.remap)
        stream = BagStream(a.bag)
        for _ in stream:      # a first look: readable at all, and damaged or not
            pass
    except (BagReadError, ValueError) as exc:
        print(f"mcap_replay: error: {exc}", file=sys.stderr)
        return 2
    if stream.damaged:
        print(f"mcap_replay: warning: {stream.path} is truncated or damaged ({stream.problem}); "
              "playing what is readable", file=sys.stderr)
    ctx = rclpy.Context()
    if not init_or_explain("mcap_replay", ros_args, ctx):
        return 2
    try:
        node = rclpy.create_node("mcap_replay", context=ctx)
        try:
            player = Player(node, stream.source, a.topics, remap, a.rate, a.start_offset, a.clock)
        except ValueError as exc:
            print(f"mcap_replay: error: {exc}", file=sys.stderr)
            return 2
        ex = make_executor("single", context=ctx)
        ex.add_node(node)
        end = time.monotonic() + a.wait_for_subscribers
        while time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
        progress = None
        if not a.quiet:
            from tqdm import tqdm
            progress = lambda it, total: tqdm(it, total=total, desc="replay", unit="msg")  # noqa: E731
        try:
            while True:
                player.play(ex, progress)
                if not a.loop or not ctx.ok():
                    break
            while a.pause_at_end and ctx.ok():
                ex.spin_once(timeout_sec=0.1)
        except KeyboardInterrupt:
            pass
        print(f"mcap_replay: {player.sent} messages published", file=sys.stderr)
        return 0
    finally:
        rclpy.try_shutdown(context=ctx)


if __name__ == "__main__":
    sys.exit(main())
