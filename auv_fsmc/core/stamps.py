"""Which input stamps a node may use: one rule for guidance and controller (ROS-free).

A stream of odometry stamps must move forward, by plausible steps. A single message with a
stamp far in the future (a hostile or broken publisher, 2^31 - 1 s) must not make every later
message look "backwards" and lock a node out, and a message whose content is rejected must
not move the time base at all. So:

- `classify(ns)` says what a stamp is, before the content is looked at: NEW (usable), REPEAT
  (the last accepted stamp again: a lock-step re-send), or a reason to reject it (BACKWARDS,
  JUMP: more than `max_jump_ns` ahead of the last accepted stamp).
- `accept(ns)` moves the time base; the node calls it only once the content is valid.
- Re-synchronisation: when `resync_count` rejected stamps form a consistent stream of their own
  (non-decreasing, each within `max_jump_ns` of the one before) while nothing was accepted, that
  stream is the real one (a restarted plant, or the first message was the bad one): the gate
  adopts it. Rejected stamps that fit no stream start another (up to MAX_CANDIDATES), so stray
  rejected messages never reset a restart in progress. With the receive time `now` [s] given
  (the nodes do), the stream must also have lasted `resync_time` of it: a burst of ten forged
  stamps, or one stamp sent ten times at once, is no stream; the real stream, while it still
  flows, is accepted and clears every candidate.

What this cannot do: tell a restarted source from a forger once the real stream has stopped for
resync_time. Any publisher on the domain may send odometry; the gate bounds what it can do while
the real stream flows (nothing is adopted), not after (see docs/time.md).
"""
from enum import Enum

NS = 1_000_000_000


class Stamp(Enum):
    NEW = "new"
    REPEAT = "repeat"
    BACKWARDS = "stamp went backwards"
    JUMP = "stamp jumped implausibly far ahead"


MAX_CANDIDATES = 4


class StampGate:
    def __init__(self, max_jump_s=10.0, resync_count=10, resync_time=1.0):
        self.max_jump_ns = int(max_jump_s * NS)
        self.resync_count = int(resync_count)
        self.resync_time = float(resync_time)
        self.last = None        # last accepted stamp [ns]
        self._runs = []         # candidate streams of rejected stamps: [last ns, count, first receive time]
        self.resyncs = 0
        self.backwards_resyncs = 0   # of them, to an earlier time base (a source restarted its clock)

    def classify(self, ns, now=None):
        """NEW, REPEAT, BACKWARDS or JUMP for a stamp `ns` [ns] received at `now` [s] (None: no
        duration asked of a stream); does not change the gate except for counting a rejected stamp
        towards a re-synchronisation."""
        last = self.last
        if last is None:
            return Stamp.NEW
        if ns == last:
            return Stamp.REPEAT
        if last < ns <= last + self.max_jump_ns:
            return Stamp.NEW
        verdict = Stamp.BACKWARDS if ns < last else Stamp.JUMP
        run = next((r for r in self._runs if r[0] <= ns <= r[0] + self.max_jump_ns), None)
        if run is None:
            run = [ns, 0, now]
            self._runs.append(run)
            if len(self._runs) > MAX_CANDIDATES:
                del self._runs[0]          # the oldest candidate goes
        run[0], run[1] = ns, run[1] + 1
        lasted = now is None or run[2] is None or now - run[2] >= self.resync_time
        if run[1] >= self.resync_count and lasted:     # a consistent stream of its own: adopt it
            self.resyncs += 1
            self.backwards_resyncs += verdict is Stamp.BACKWARDS
            self.last = None
            self._runs.clear()
            return Stamp.NEW
        return verdict

    def accept(self, ns):
        """The content of the message stamped `ns` was valid: it is the new time base."""
        self.last = ns
        self._runs.clear()
