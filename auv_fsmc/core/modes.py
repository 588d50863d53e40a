"""The controller's operating modes and every allowed transition (ROS-free).

The node feeds events; the table says where each leads. What the node commands in each mode:

| mode | meaning | command |
|---|---|---|
| WAITING | started, no usable odometry yet | nothing |
| TRACKING | odometry and a usable reference | the control law |
| SAFE | odometry, but no usable reference for `input_timeout` | the safe action (zero wrench, or hold depth and heading) |
| NO_ODOM | no odometry for `input_timeout` | zero wrench |
"""
from enum import Enum


class Mode(Enum):
    WAITING = "waiting"
    TRACKING = "tracking"
    SAFE = "safe"
    NO_ODOM = "no_odom"


class Event(Enum):
    REFERENCE_USED = "a command was computed from odometry and a usable reference"
    REFERENCE_BACK = "a fresh reference arrived while in the safe action"
    REFERENCE_MISSING = "odometry waited input_timeout for a usable reference"
    ODOM_STALE = "no odometry for input_timeout"


# (mode, event) -> next mode. A pair that is not here leaves the mode unchanged.
TRANSITIONS = {
    (Mode.WAITING, Event.REFERENCE_USED): Mode.TRACKING,
    (Mode.WAITING, Event.REFERENCE_MISSING): Mode.SAFE,
    (Mode.TRACKING, Event.REFERENCE_MISSING): Mode.SAFE,
    (Mode.TRACKING, Event.ODOM_STALE): Mode.NO_ODOM,
    (Mode.SAFE, Event.REFERENCE_USED): Mode.TRACKING,
    (Mode.SAFE, Event.REFERENCE_BACK): Mode.TRACKING,
    (Mode.SAFE, Event.ODOM_STALE): Mode.NO_ODOM,
    (Mode.NO_ODOM, Event.REFERENCE_USED): Mode.TRACKING,
    (Mode.NO_ODOM, Event.REFERENCE_MISSING): Mode.SAFE,
}


def next_mode(mode, event):
    """The mode after `event` in `mode` (unchanged where the table has no entry)."""
    if not isinstance(mode, Mode) or not isinstance(event, Event):
        raise TypeError(f"next_mode({mode!r}, {event!r}): not a Mode and an Event")
    return TRANSITIONS.get((mode, event), mode)
