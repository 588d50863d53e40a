"""mcap_replay: republish the topics of an MCAP bag with their recorded timing, like `ros2 bag play`.

Plays our files and bags written by other tools (any type whose Python class is installed):
the serialized messages are published as they are, never re-encoded.
"""
import argparse
import sys
import time
from collections import Counter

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
        self.sent_by_topic = Counter()     # what was published, per recorded topic
        self.lag = 0.0                     # the longest a message was published after its due time [s]

    def unmatched(self):
        """{output topic: (matched, discovered)} of the played topics whose subscriptions in the
        graph are not all matched by the player's publisher yet."""
        out = {}
        for pub in self.pubs.values():
            found, matched = self.node.count_subscribers(pub.topic_name), pub.get_subscription_count()
            if matched < found:
                out[pub.topic_name] = (matched, found)
        return out

    def wait_for_subscribers(self, executor, expect=0, timeout=10.0, settle=0.5):
        """Spin until every subscription that discovery has found on the played topics is matched,
        the graph has not changed for `settle` seconds, and at least `expect` subscriptions are
        matched in all (a subscriber the player must not start without); at most `timeout` s.
        Returns (True, {}) or (False, what is missing) when the time ran out."""
        end, stable_since, last = time.monotonic() + timeout, time.monotonic(), None
        while True:
            executor.spin_once(timeout_sec=0.02)
            now = time.monotonic()
            state = tuple((p.get_subscription_count(), self.node.count_subscribers(p.topic_name))
                          for p in self.pubs.values())
            if state != last:
                last, stable_since = state, now
            matched = sum(m for m, _ in state)
            if not self.unmatched() and matched >= expect and now - stable_since >= settle:
                return True, {}
            if now >= end:
                missing = self.unmatched()
                if matched < expect:
                    missing["(all topics)"] = (matched, expect)
                return False, missing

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
            self.sent_by_topic[m.topic] += 1
            self.lag = max(self.lag, time.monotonic() - due)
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
    ap.add_argument("--wait-for-subscribers", type=float, default=10.0,
                    help="at most this many seconds to wait until every subscriber found on the played topics "
                         "is matched (and --expect-subscribers are) before playing")
    ap.add_argument("--expect-subscribers", type=int, default=0,
                    help="do not start before this many subscriptions on the played topics are matched "
                         "(bounded by --wait-for-subscribers)")
    ap.add_argument("--quiet", action="store_true")
    a, ros_args = ap.parse_known_args(argv)
    from ..nodes.runtime import init_or_explain, make_executor, stray_arguments
    if stray_arguments(ros_args):     # rcl would drop them silently
        ap.error(f"unrecognized arguments: {' '.join(stray_arguments(ros_args))} (ROS arguments go after --ros-args)")
    if not (0.0 <= a.wait_for_subscribers <= 3600.0) or a.expect_subscribers < 0:
        ap.error(f"--wait-for-subscribers {a.wait_for_subscribers} / --expect-subscribers {a.expect_subscribers}: "
                 "must be 0-3600 s and >= 0")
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
        ok, missing = player.wait_for_subscribers(ex, a.expect_subscribers, a.wait_for_subscribers)
        if not ok:
            print(f"mcap_replay: warning: after {a.wait_for_subscribers:g} s not every subscriber is matched ("
                  + ", ".join(f"{t}: {m} of {n}" for t, (m, n) in missing.items())
                  + "); playing anyway: what they miss is lost to them", file=sys.stderr)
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
        print(f"mcap_replay: {player.sent} messages published: "
              + ", ".join(f"{t} {n}" for t, n in sorted(player.sent_by_topic.items())), file=sys.stderr)
        if player.lag > 0.5:
            print(f"mcap_replay: warning: could not keep up with --rate {a.rate:g}: messages went out up to "
                  f"{player.lag:.2f} s after their time", file=sys.stderr)
        return 0
    finally:
        rclpy.try_shutdown(context=ctx)


if __name__ == "__main__":
    sys.exit(main())
