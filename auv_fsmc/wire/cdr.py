"""Hand-written CDR (little-endian XCDR1, as rmw_fastrtps uses) for the messages of the
per-step loop: nav_msgs/Odometry, geometry_msgs/WrenchStamped (and AccelStamped, laid out
alike), sensor_msgs/JointState and rosgraph_msgs/Clock.

Why: with rclpy every received message becomes a tree of Python objects (an Odometry is
15 of them, about 40 us) and every published one is converted field by field; the loop
needs twenty numbers of each. Packing and unpacking those numbers with `struct` at their
fixed offsets is several times faster, and the bytes are ordinary CDR that any ROS 2 node,
rosbag2 and Foxglove read. Tests check both directions against rclpy's own serializer.
"""
import struct

HEADER = b"\x00\x01\x00\x00"   # encapsulation: CDR, little endian
_Q_TIME = struct.Struct("<iI")


class CdrError(ValueError):
    pass


class _W:
    """Appends CDR fields with their alignment (relative to the payload after the header)."""
    __slots__ = ("parts", "n")

    def __init__(self):
        self.parts, self.n = [HEADER], 0

    def align(self, a):
        pad = (-self.n) % a
        if pad:
            self.parts.append(b"\x00" * pad)
            self.n += pad

    def raw(self, b):
        self.parts.append(b)
        self.n += len(b)

    def string(self, s):
        b = s.encode()
        self.align(4)
        self.raw(struct.pack("<I", len(b) + 1) + b + b"\x00")

    def header(self, ns, frame):
        sec, nsec = divmod(int(ns), 1_000_000_000)
        self.raw(_Q_TIME.pack(sec, nsec))
        self.string(frame)

    def doubles(self, vals):
        self.align(8)
        self.raw(struct.pack(f"<{len(vals)}d", *vals))

    def bytes(self):
        return b"".join(self.parts)


class _R:
    __slots__ = ("b", "o")

    def __init__(self, data):
        if len(data) < 4 or data[:2] != b"\x00\x01":
            raise CdrError("not little-endian CDR")
        self.b, self.o = memoryview(data)[4:], 0

    def align(self, a):
        self.o += (-self.o) % a

    def string(self):
        self.align(4)
        (n,) = struct.unpack_from("<I", self.b, self.o)
        s = bytes(self.b[self.o + 4:self.o + 3 + n]).decode()
        self.o += 4 + n
        return s

    def header(self):
        sec, nsec = _Q_TIME.unpack_from(self.b, self.o)
        if nsec >= 1_000_000_000:   # builtin_interfaces/Time: nanosec in [0, 1e9)
            raise CdrError(f"stamp nanosec {nsec} is not normalised (must be < 1e9)")
        self.o += 8
        return sec * 1_000_000_000 + nsec, self.string()

    def doubles(self, n):
        self.align(8)
        v = struct.unpack_from(f"<{n}d", self.b, self.o)
        self.o += 8 * n
        return v


_ZERO36 = (0.0,) * 36


def pack_odometry(stamp_ns, frame, child, pos, quat, lin, ang, pose_cov=_ZERO36, twist_cov=_ZERO36):
    w = _W()
    w.header(stamp_ns, frame)
    w.string(child)
    w.doubles(tuple(pos) + tuple(quat) + tuple(pose_cov))
    w.doubles(tuple(lin) + tuple(ang) + tuple(twist_cov))
    return w.bytes()


def unpack_odometry(data):
    """-> (stamp_ns, frame, child, pos(3), quat(4: x, y, z, w), lin(3), ang(3))."""
    try:
        r = _R(data)
        stamp, frame = r.header()
        child = r.string()
        p = r.doubles(7)
        r.doubles(36)
        t = r.doubles(6)
        return stamp, frame, child, p[:3], p[3:7], t[:3], t[3:6]
    except (struct.error, UnicodeDecodeError) as exc:
        raise CdrError(f"truncated or malformed Odometry: {exc}") from None


def pack_wrench(stamp_ns, frame, force, torque):
    w = _W()
    w.header(stamp_ns, frame)
    w.doubles(tuple(force) + tuple(torque))
    return w.bytes()


def unpack_wrench(data):
    """-> (stamp_ns, frame, force(3), torque(3))."""
    try:
        r = _R(data)
        stamp, frame = r.header()
        v = r.doubles(6)
        return stamp, frame, v[:3], v[3:]
    except (struct.error, UnicodeDecodeError) as exc:
        raise CdrError(f"truncated or malformed WrenchStamped: {exc}") from None


# geometry_msgs/AccelStamped is laid out as WrenchStamped: a header and two Vector3
pack_accel = pack_wrench


def unpack_accel(data):
    """-> (stamp_ns, frame, linear(3), angular(3))."""
    try:
        return unpack_wrench(data)
    except CdrError as exc:
        raise CdrError(str(exc).replace("WrenchStamped", "AccelStamped")) from None


def joint_state_prefix(frame, names):
    """The part of a JointState after the stamp that does not change between messages."""
    w = _W()
    w.raw(b"\x00" * 8)          # the stamp's place, for alignment
    w.string(frame)
    w.align(4)
    w.raw(struct.pack("<I", len(names)))
    for n in names:
        w.string(n)
    w.align(4)
    return w.bytes()[4 + 8:], w.n


def pack_joint_state(stamp_ns, prefix, positions):
    """JointState with the names of `prefix` (joint_state_prefix), `positions`, no velocity/effort."""
    body, n = prefix
    sec, nsec = divmod(int(stamp_ns), 1_000_000_000)
    count = struct.pack("<I", len(positions))
    n += 4
    pad = b"\x00" * ((-n) % 8) if positions else b""
    n += len(pad)
    vals = struct.pack(f"<{len(positions)}d", *positions)
    n += len(vals)
    tail = b"\x00" * ((-n) % 4) + b"\x00\x00\x00\x00" * 2   # empty velocity and effort
    return HEADER + _Q_TIME.pack(sec, nsec) + body + count + pad + vals + tail


def _seq(r):
    r.align(4)
    (m,) = struct.unpack_from("<I", r.b, r.o)
    r.o += 4
    return r.doubles(m) if m else ()


_JS_PREFIXES = []     # (frame + names bytes, frame, names, payload offset after them): the last few seen
_JS_KEEP = 8


def unpack_joint_state(data, effort=False):
    """-> (stamp_ns, frame, names, positions) of a sensor_msgs/JointState, or with effort=True
    (stamp_ns, frame, names, efforts) (thruster_cmd carries its thrusts there). The frame and
    names of a publisher do not change between its messages: a message whose bytes there equal
    one of the last few seen is read from the positions on (what makes a 30-name
    controller/state cost about 1 us, not 16)."""
    try:
        r = _R(data)
        b = r.b
        sec, nsec = _Q_TIME.unpack_from(b, 0)
        if nsec >= 1_000_000_000:   # builtin_interfaces/Time: nanosec in [0, 1e9)
            raise CdrError(f"stamp nanosec {nsec} is not normalised (must be < 1e9)")
        stamp = sec * 1_000_000_000 + nsec
        for pre, frame, names, o in _JS_PREFIXES:
            if len(b) >= o and b[8:o] == pre:
                r.o = o
                break
        else:
            r.o = 8
            frame = r.string()
            r.align(4)
            (n,) = struct.unpack_from("<I", r.b, r.o)
            r.o += 4
            names = tuple(r.string() for _ in range(n))
            _JS_PREFIXES.insert(0, (bytes(b[8:r.o]), frame, names, r.o))
            del _JS_PREFIXES[_JS_KEEP:]
        pos = _seq(r)
        if not effort:
            return stamp, frame, names, pos
        _seq(r)                                   # velocity
        return stamp, frame, names, _seq(r)
    except (struct.error, UnicodeDecodeError) as exc:
        raise CdrError(f"truncated or malformed JointState: {exc}") from None


def pack_clock(ns):
    sec, nsec = divmod(int(ns), 1_000_000_000)
    return HEADER + _Q_TIME.pack(sec, nsec)
