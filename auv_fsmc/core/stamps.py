"""Which input stamps a node may use: one rule for guidance and controller (ROS-free).

A stream of odometry stamps must move forward, by plausible steps. A single message with a
stamp far in the future (a hostile or broken publisher, 2^31 - 1 s) must not make every later
message look "backwards" and lock a node out, and a message whose content is rejected must
not move the time base at all. So:

- `classify(ns)` says what a stamp is, before the content is looked at: NEW (usable), REPEAT
  (the last accepted stamp again: a lock-step re-send), or a reason to reject it (BACKWARDS,
  JUMP: more than `max_jump_ns` ahead of the last accepted stamp).
- `accept(ns)` moves the time base; the node calls it only once the content is valid.
- Re-synchronisation: when `resync_count` rejected stamps in a row form a consistent stream
  of their own (non-decreasing, each within `max_jump_ns` of the one before), that stream is
  the real one (a restarted plant, or the first message was the bad one): the gate adopts it.
"""
from enum import Enum

NS = 1_000_000_000


class Stamp(Enum):
    NEW = "new"
    REPEAT = "repeat"
    BACKWARDS = "stamp went backwards"
    JUMP = "stamp jumped implausibly far ahead"


class StampGate:
    def __init__(self, max_jump_s=10.0, resync_count=10):
        self.max_jump_ns = int(max_jump_s * NS)
        self.resync_count = int(resync_count)
        self.last = None        # last accepted stamp [ns]
        self._run = []          # consecutive rejected stamps, if they are consistent with each other
        self.resyncs = 0

    def classify(self, ns):
        """NEW, REPEAT, BACKWARDS or JUMP for a stamp `ns` [ns]; does not change the gate except
        for counting a rejected stamp towards a re-synchronisation."""
        last = self.last
        if last is None:
            return Stamp.NEW
        if ns == last:
            return Stamp.REPEAT
        if last < ns <= last + self.max_jump_ns:
            return Stamp.NEW
        verdict = Stamp.BACKWARDS if ns < last else Stamp.JUMP
        run = self._run
        if run and not (run[-1] <= ns <= run[-1] + self.max_jump_ns):
            run.clear()
        run.append(ns)
        if len(run) >= self.resync_count:     # a consistent stream of its own: adopt it
            self.resyncs += 1
            self.last = None
            run.clear()
            return Stamp.NEW
        return verdict

    def accept(self, ns):
        """The content of the message stamped `ns` was valid: it is the new time base."""
        self.last = ns
        self._run.clear()
