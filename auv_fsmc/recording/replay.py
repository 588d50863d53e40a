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
from .reader import BagReadError, read_bag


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
        if rate <= 0:
            raise ValueError(f"rate = {rate} is not allowed: must be > 0")
        self.node, self.rate, self.clock = node, float(rate), clock
        remap = remap or {}
        keep = set(topics) if topics else None
        msgs = [m for m in bag.messages if (keep is None or m.topic in keep) and not (clock and m.topic == "/clock")]
        self.t0 = (msgs[0].log_time if msgs else 0) + int(start_offset * 1e9)
        self.messages = [m for m in msgs if m.log_time >= self.t0]
        self.pubs = {}
        for topic, (type_name, meta) in bag.channels.items():
            if keep is not None and topic not in keep:
                continue
            try:
                cls = msgdefs.message_class(type_name)
            except msgdefs.DefinitionNotFound as exc:
                node.get_logger().warn(f"skipping {topic}: {exc}")
                self.messages = [m for m in self.messages if m.topic != topic]
                continue
            try:
                profiles = load_profiles(meta.get("offered_qos_profiles", ""))
            except (ValueError, TypeError, AttributeError, yaml.YAMLError) as exc:
                node.get_logger().warn(f"{topic}: unreadable recorded QoS ({exc}); offering rosbag2's default")
                profiles = []
            self.pubs[topic] = node.create_publisher(cls, remap.get(topic, topic), adapt_offer(profiles))
        self.pub_clock = node.create_publisher(Clock, "/clock", 10) if clock else None
        self.sent = 0

    def play(self, executor, progress=None):
        """Publish every message at (log_time - t0) / rate after the start; returns the count."""
        start = time.monotonic()
        it = progress(self.messages) if progress else self.messages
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
            pub = self.pubs.get(m.topic)
            if pub is not None:
                pub.publish(m.data)   # serialized bytes, published raw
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
    try:
        remap = parse_remaps(a.remap)
        bag = read_bag(a.bag)
    except (BagReadError, ValueError) as exc:
        print(f"mcap_replay: error: {exc}", file=sys.stderr)
        return 2
    if bag.truncated:
        print(f"mcap_replay: warning: {bag.path} is truncated ({bag.problem}); playing what is readable",
              file=sys.stderr)
    from ..nodes.runtime import init_or_explain, make_executor
    ctx = rclpy.Context()
    if not init_or_explain("mcap_replay", ros_args, ctx):
        return 2
    try:
        node = rclpy.create_node("mcap_replay", context=ctx)
        try:
            player = Player(node, bag, a.topics, remap, a.rate, a.start_offset, a.clock)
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
            progress = lambda it: tqdm(it, desc="replay", unit="msg")  # noqa: E731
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
