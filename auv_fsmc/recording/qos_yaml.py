"""QoS profiles as rosbag2 (Jazzy, metadata version 9) serialises them: `offered_qos_profiles`."""
import yaml

INFINITE = {"sec": 9223372036, "nsec": 854775807}


def _duration(d):
    """rclpy Duration -> {sec, nsec}; 0 stays 0 (unspecified), 2^63 - 1 ns is rmw's infinity."""
    ns = int(getattr(d, "nanoseconds", 0))
    if ns >= 0x7FFFFFFFFFFFFFFF:
        return dict(INFINITE)
    return {"sec": max(ns, 0) // 1_000_000_000, "nsec": max(ns, 0) % 1_000_000_000}


def _name(policy):
    n = getattr(policy, "name", str(policy)).lower()
    return {"system_default": "system_default"}.get(n, n)


def profile_dict(q):
    """An rclpy QoSProfile -> the dict rosbag2 writes for it."""
    return {
        "history": _name(q.history),
        "depth": int(q.depth),
        "reliability": _name(q.reliability),
        "durability": _name(q.durability),
        "deadline": _duration(q.deadline),
        "lifespan": _duration(q.lifespan),
        "liveliness": _name(q.liveliness),
        "liveliness_lease_duration": _duration(q.liveliness_lease_duration),
        "avoid_ros_namespace_conventions": bool(q.avoid_ros_namespace_conventions),
    }


def dump_profiles(profiles):
    """A list of rclpy QoSProfiles -> the YAML string of the MCAP channel metadata."""
    dicts = [profile_dict(q) for q in profiles]
    return yaml.safe_dump(dicts, default_flow_style=False, sort_keys=False).strip() if dicts else ""


def load_profiles(text):
    """The YAML string -> list of rclpy QoSProfiles (for replay)."""
    from rclpy.duration import Duration
    from rclpy.qos import (DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile,
                           ReliabilityPolicy)
    out = []
    for d in yaml.safe_load(text or "") or []:
        def pol(enum, key, default):
            v = d.get(key, default)
            if isinstance(v, int):
                return enum(v)
            return enum[str(v).upper()] if str(v).upper() in enum.__members__ else enum[default.upper()]

        def dur(key):
            v = d.get(key) or INFINITE
            ns = int(v.get("sec", 0)) * 1_000_000_000 + int(v.get("nsec", 0))
            return Duration(nanoseconds=min(ns, 0x7FFFFFFFFFFFFFFF))
        out.append(QoSProfile(history=pol(HistoryPolicy, "history", "keep_last"), depth=max(int(d.get("depth", 10)), 1),
                              reliability=pol(ReliabilityPolicy, "reliability", "reliable"),
                              durability=pol(DurabilityPolicy, "durability", "volatile"),
                              deadline=dur("deadline"), lifespan=dur("lifespan"),
                              liveliness=pol(LivelinessPolicy, "liveliness", "automatic"),
                              liveliness_lease_duration=dur("liveliness_lease_duration")))
    return out


DEFAULT_DEPTH = 10   # rmw_qos_profile_default.depth, what rosbag2's default_history() keeps


def adapt_offer(profiles):
    """The QoS a player offers for a topic recorded with these offered profiles: rosbag2_transport's
    rule (Rosbag2QoS::adapt_offer_to_recorded_offers). When every recorded offer agrees in the
    policies that decide compatibility (reliability, durability, deadline, liveliness and its
    lease), the first with the default history (keep-last 10); otherwise, or with none, the
    default offer (keep-last 10, reliable, volatile). A policy recorded as `unknown` or
    `system_default` (what discovery reports for a Fast DDS publisher's history, and what other
    tools may write) cannot make a publisher: it becomes rosbag2's default for that policy."""
    from rclpy.qos import (DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile,
                           ReliabilityPolicy)
    default = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=DEFAULT_DEPTH,
                         reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)
    if not profiles:
        return default

    def key(q):
        return (q.reliability, q.durability, q.deadline.nanoseconds, q.liveliness,
                q.liveliness_lease_duration.nanoseconds)
    if any(key(q) != key(profiles[0]) for q in profiles[1:]):
        return default
    q = profiles[0]
    unset = ("UNKNOWN", "SYSTEM_DEFAULT")
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=DEFAULT_DEPTH,
        reliability=ReliabilityPolicy.RELIABLE if q.reliability.name in unset else q.reliability,
        durability=DurabilityPolicy.VOLATILE if q.durability.name in unset else q.durability,
        deadline=q.deadline, lifespan=q.lifespan,
        liveliness=LivelinessPolicy.AUTOMATIC if q.liveliness.name in unset else q.liveliness,
        liveliness_lease_duration=q.liveliness_lease_duration)
