"""Subscriptions that meet the QoS their publishers offer, as rosbag2's recorder and player adapt.

A vehicle driver publishes odometry with the sensor-data QoS (best effort: mavros'
`local_position/odom` and most drivers); the package's own nodes publish reliable, so that
lock-step never loses a step. A reliable subscription does not match a best-effort publisher
at all (rmw only warns), so every input of every node is an `Input`:

- `input_qos: auto` (the default): reliable while every publisher offers reliable (or none is
  there yet), best effort as soon as one offers best effort. The subscription is made again
  with the new reliability when the graph changes (rmw's incompatible-QoS event, and the
  node's once-a-second health check).
- `input_qos: reliable` / `best_effort`: fixed. A publisher the subscription cannot match is
  reported: `problem` names the topic, the publishers and both QoS, and the node's
  `diagnostics` says so at ERROR (nodes/health.py).

Durability: volatile (the nodes want the newest data, not a history), or, with
`follow_durability` (the recorder), transient-local when every publisher offers it.
"""
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

POLICIES = ("auto", "reliable", "best_effort")


def policy_name(p):
    """'reliable', 'best_effort', 'transient_local', 'volatile' (the enums' own names, as ros2 CLI prints them)."""
    return p.name.lower() if hasattr(p, "name") else str(p)


def wanted_qos(policy, offered, follow_durability=False):
    """(reliability, durability) a subscription should request, given the publishers' offered
    QoSProfiles, as rosbag2 chooses: reliable only when every publisher offers it."""
    if policy == "reliable":
        rel = ReliabilityPolicy.RELIABLE
    elif policy == "best_effort" or any(q.reliability == ReliabilityPolicy.BEST_EFFORT for q in offered):
        rel = ReliabilityPolicy.BEST_EFFORT     # one best-effort offer: best effort meets them all
    else:
        rel = ReliabilityPolicy.RELIABLE
    dur = DurabilityPolicy.VOLATILE
    if follow_durability and offered and all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offered):
        dur = DurabilityPolicy.TRANSIENT_LOCAL
    return rel, dur


def unmatched(reliability, durability, publishers):
    """The publishers (rclpy TopicEndpointInfo) a subscription of this reliability and durability
    cannot match: a reliable one does not hear best effort, a transient-local one not volatile."""
    bad = []
    for p in publishers:
        q = p.qos_profile
        if (reliability == ReliabilityPolicy.RELIABLE and q.reliability == ReliabilityPolicy.BEST_EFFORT) or (
                durability == DurabilityPolicy.TRANSIENT_LOCAL and q.durability == DurabilityPolicy.VOLATILE):
            bad.append(p)
    return bad


class Input:
    def __init__(self, node, msg_type, topic, callback, policy="auto", depth=10, raw=True, follow_durability=False,
                 reliability=None, durability=None):
        """An adaptive subscription of `node` to `topic`. reliability/durability: what to request
        before any publisher is seen (default: reliable, volatile)."""
        if policy not in POLICIES:
            raise ValueError(f"input QoS policy {policy!r}: must be one of {list(POLICIES)}")
        self.node, self.msg_type, self.callback = node, msg_type, callback
        self.policy, self.depth, self.raw, self.follow = policy, depth, raw, follow_durability
        self.reliability = reliability or (ReliabilityPolicy.BEST_EFFORT if policy == "best_effort"
                                           else ReliabilityPolicy.RELIABLE)
        self.durability = durability or DurabilityPolicy.VOLATILE
        self.topic = node.resolve_topic_name(topic) if not topic.startswith("/") else topic
        self.problem = None      # what cannot be matched, or None
        self.changes = 0         # times the subscription was made again with another QoS
        self.incompatible_events = 0
        self.sub = self._make()

    def _make(self):
        q = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=self.depth, reliability=self.reliability,
                       durability=self.durability)
        events = SubscriptionEventCallbacks(incompatible_qos=self._on_incompatible)
        return self.node.create_subscription(self.msg_type, self.topic, self.callback, q, raw=self.raw,
                                             event_callbacks=events)

    @property
    def qos_text(self):
        return f"{policy_name(self.reliability)}/{policy_name(self.durability)}"

    def _on_incompatible(self, _info):
        self.incompatible_events += 1
        self.adapt()

    def adapt(self):
        """Look at the publishers now: make the subscription again when auto calls for another
        QoS; return the problem text (a publisher that cannot be matched) or None."""
        pubs = self.node.get_publishers_info_by_topic(self.topic)
        offered = [p.qos_profile for p in pubs]
        if self.policy == "auto" or self.follow:
            rel, dur = wanted_qos(self.policy, offered, self.follow)
            if (rel, dur) != (self.reliability, self.durability) and pubs:
                before = self.qos_text
                self.node.destroy_subscription(self.sub)
                self.reliability, self.durability = rel, dur
                self.sub = self._make()
                self.changes += 1
                self.node.get_logger().info(f"{self.topic}: subscribing {self.qos_text} (was {before}) to meet "
                                            f"its publishers")
        bad = unmatched(self.reliability, self.durability, pubs)
        if bad:
            who = ", ".join(f"{p.node_namespace.rstrip('/')}/{p.node_name} offers "
                            f"{policy_name(p.qos_profile.reliability)}/{policy_name(p.qos_profile.durability)}"
                            for p in bad)
            self.problem = (f"QoS mismatch on {self.topic}: {who}; this node requests {self.qos_text} "
                            f"(input_qos {self.policy}): no messages from it")
        else:
            self.problem = None
        return self.problem
