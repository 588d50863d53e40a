"""Assemble a run from recorded messages (already translated to core types), step by step,
in bounded memory.

Records arrive per topic, keyed by their stamp; a step is complete when odometry, reference,
guidance status, command and controller state with the same stamp are all there. Complete
steps enter, in stamp order, the exact streaming metrics (core/metrics.py) and a row store
that keeps every step (max_points=None) or at most max_points of them, evenly spaced (every
2^j-th step; j grows as the run does), for figures. The same path serves a live mission
(mission_runner) and a recorded MCAP log (the report), so a run's metrics are computed one
way only. The first step that reports the mission complete ends the run (where the core
simulator stops too).

The true state (a simulator's ground truth, plant_sim's pose_gt) is optional and never holds a
step back: a step takes the truth stamped with it if it has come (plant_sim sends it before the
odometry), else its odometry, counted as `truth_missing`. Once the first block of steps has gone
into the metrics without any truth, a truth that comes later is not used (`truth_late`): a run's
figures are judged on one state throughout. With the route (set_route), the track is judged too
(core/mission_judge.py), until the guidance takes a new route.
"""
import math
import operator

import numpy as np

from .control import DOFS, EFFORT_COLUMNS, effort_components
from .metrics import T_SETTLE, T_TRANSIENT, MetricsAccumulator
from .mission_judge import TrackJudge
from .simulator import REF_FIELDS, SimResult

STATE_FIELDS = ("error", "s", "d_hat", "B1", "B2", "B3", "B4", "B5", "saturated", "tau")
STATUS_FIELDS = ("target_waypoint", "cross_track", "along_track_to_go", "complete", "reached", "missed",
                 "miss_distance", "odom_outliers", "circling", "arrival_distance", "route_id", "route_stamp",
                 "route_waypoints")
NAV, REF, ACC, STATUS, TAU, STATE, TRUTH = range(7)
# a row: nav (13) | reference (7: psi_d r_d z_d z_dot_d u_d x_aim y_aim) | its accelerations (3: r_dot_d
# z_ddot_d u_dot_d) | status (13) | tau (6) | state (3 x 10) | the true state (13: nav's when none came)
WIDTHS = (13, 7, 3, len(STATUS_FIELDS), 6, len(DOFS) * len(STATE_FIELDS), 13)
ACC_FIELDS = ("r_dot_d", "z_ddot_d", "u_dot_d")
_ST = {name: i for i, name in enumerate(STATUS_FIELDS)}
OFFS = np.cumsum((0,) + WIDTHS)
_ref_row = operator.attrgetter(*REF_FIELDS[:WIDTHS[REF]])   # psi_d r_d z_d z_dot_d u_d x_aim y_aim
BLOCK = 512            # steps per metrics update
MAX_PENDING = 256      # incomplete stamps kept waiting for their other parts


class RowStore:
    """Rows of floats: all of them, or at most `cap` evenly spaced ones (stride doubling)."""

    def __init__(self, width, cap=None):
        self.cap = cap
        self.stride, self.n_seen, self.n = 1, 0, 0
        self.a = np.empty((cap if cap else 1024, width))

    def add(self, rows):
        for row in rows:
            if self.n_seen % self.stride == 0:
                if self.n == self.a.shape[0]:
                    if self.cap:                 # full: keep every other row, take every 2nd from now
                        self.a[:self.n // 2] = self.a[0:self.n:2]
                        self.n //= 2
                        self.stride *= 2
                        if self.n_seen % self.stride:
                            self.n_seen += 1
                            continue
                    else:
                        self.a = np.concatenate((self.a, np.empty_like(self.a)))
                self.a[self.n] = row
                self.n += 1
            self.n_seen += 1

    def rows(self):
        return self.a[:self.n]


class RunLog:
    def __init__(self, max_points=None, t_transient=T_TRANSIENT, accelerations=None, t_settle=T_SETTLE,
                 effort_columns=EFFORT_COLUMNS["heave"]):
        """max_points: keep at most this many steps for result() (figures); the metrics always
        cover every step. accelerations: True, a step also waits for the reference's
        accelerations (guidance/accel); False, they are zero (a guidance that publishes none);
        None, waits for them from the first one added on. effort_columns: the cmd_wrench
        components of the surge, depth and heading commands (core/control.py EFFORT_COLUMNS)."""
        self.effort_columns = tuple(effort_columns)
        self._parts = {}
        self._acc_required = bool(accelerations)
        self._acc_auto = accelerations is None
        self.last_key = None          # stamp of the latest step taken
        self.complete = False
        self.dropped = 0              # steps that could not be completed or came out of order
        self.acc = MetricsAccumulator(t_transient, t_settle, effort_components(self.effort_columns))
        self.store = RowStore(int(OFFS[-1]), max_points)
        self._block = []
        self.arrivals, self.misses, self.arrival_distances, self._prev = [], [], [], None
        self._route = 0.0             # route_id of guidance/status: the start-up route is 0
        self.outliers, self.circling = 0, False
        self._truth = {}              # stamp -> true state (13-tuple) not yet taken by a step
        self.truth_on = None          # None: not decided yet (the first block decides); True, False
        self.truth_missing = self.truth_late = self.truth_rejected = 0
        self.route = None             # (waypoints, R) set by set_route; None once the guidance takes a new route

    def set_route(self, waypoints, radius):
        """The route the guidance flies ((n, 3) NED, acceptance radius [m]): the track is judged on it
        (core/mission_judge.py); before any step."""
        if self.acc.n or self._block:
            raise RuntimeError("a RunLog's route is set before its first step")
        self.acc.judge = TrackJudge(waypoints, radius)
        self.route = (self.acc.judge.wps, self.acc.judge.R)

    def add_truth(self, key, nav):
        """The true state stamped key (a NavState), beside the odometry."""
        if self.truth_on is False:
            self.truth_late += 1
            return
        if self.complete or (self.last_key is not None and key <= self.last_key):
            return
        row = nav.as_tuple()
        if not all(map(math.isfinite, row)):      # not a state: the step takes its odometry (truth_missing)
            self.truth_rejected += 1
            return
        self._truth[key] = row
        if len(self._truth) > MAX_PENDING:
            for k in sorted(self._truth)[:len(self._truth) - MAX_PENDING // 2]:
                del self._truth[k]

    def set_effort_columns(self, columns):
        """Set effort_columns (a bag says which controller it recorded only as it is read); before any step."""
        if self.acc.n or self._block:
            raise RuntimeError("a RunLog's effort columns are fixed once it has steps")
        self.effort_columns = tuple(columns)
        self.acc.components = effort_components(self.effort_columns)

    # -- records -----------------------------------------------------------------------------
    def _put(self, key, part, value):
        if self.complete or (self.last_key is not None and key <= self.last_key):
            return
        parts = self._parts.get(key)
        if parts is None:
            parts = self._parts[key] = [None] * 6
            if len(self._parts) > MAX_PENDING:
                self._prune()
        if part == ACC and self._acc_auto:
            self._acc_required = True
        if parts[part] is None:       # lock-step: the plant applies the first one for its stamp
            parts[part] = value
            if all(p is not None for i, p in enumerate(parts) if i != ACC) and (
                    parts[ACC] is not None or not self._acc_required):
                if parts[ACC] is None:
                    parts[ACC] = (0.0, 0.0, 0.0)
                self._take(key, self._parts.pop(key))

    def add_nav(self, key, nav):
        self._put(key, NAV, nav.as_tuple())

    def add_ref(self, key, ref):
        self._put(key, REF, _ref_row(ref))

    def add_accel(self, key, ff):
        """(r_dot_d, z_ddot_d, u_dot_d) of the reference stamped key."""
        self._put(key, ACC, tuple(ff))

    def add_status(self, key, values):
        """values in STATUS_FIELDS order (a log from before the waypoint counters has only the
        first 4: the missing ones are taken as 0; fields beyond the known ones are not kept)."""
        values = tuple(values[:WIDTHS[STATUS]])
        self._put(key, STATUS, values + (0.0,) * (WIDTHS[STATUS] - len(values)))

    def add_tau(self, key, tau6):
        self._put(key, TAU, tuple(tau6))

    def add_state(self, key, values):
        """controller/state in its order: surge, heave, yaw first (roll, pitch after them are not kept)."""
        self._put(key, STATE, tuple(values[:WIDTHS[STATE]]))

    def _prune(self):
        """Stamps older than the latest complete step can never complete in order: dropped."""
        for k in sorted(self._parts)[:len(self._parts) - MAX_PENDING // 2]:
            del self._parts[k]
            self.dropped += 1

    # -- steps ---------------------------------------------------------------------------------
    def _take(self, key, parts):
        for k in [k for k in self._parts if k < key]:     # overtaken: they stay incomplete
            del self._parts[k]
            self.dropped += 1
        self.last_key = key
        for k in [k for k in self._truth if k < key]:     # the truth of steps that never completed
            del self._truth[k]
        true = self._truth.pop(key, None)
        if true is None:
            if self.truth_on is not False:
                self.truth_missing += 1
            true = parts[NAV]
        row = (parts[NAV] + parts[REF] + parts[ACC] + parts[STATUS] + tuple(parts[TAU]) + tuple(parts[STATE])
               + tuple(true))
        if len(row) != OFFS[-1]:
            raise ValueError(f"a step of {len(row)} values, expected {OFFS[-1]}")
        self._block.append(row)
        t, status = parts[NAV][0], parts[STATUS]
        target = int(round(status[_ST["target_waypoint"]])) - 1
        reached, missed = int(round(status[_ST["reached"]])), int(round(status[_ST["missed"]]))
        complete = status[_ST["complete"]] > 0.5
        route = status[_ST["route_id"]]
        if self._prev is not None and route != self._route:   # a new route (guidance/route): it starts anew
            self._prev = None
            self.acc.judge = self.route = None    # not the route set: the guidance's bookkeeping judges
        self._route = route
        p_target, _, p_missed = self._prev or (1, 0, 0)     # the route starts towards waypoint 1
        passed = list(range(p_target, target + (1 if complete else 0)))    # waypoints left behind since
        # a log from before the counters (reached and missed always 0) called every passed waypoint
        # reached; two passed in one step: which of them was missed is not known (the later taken)
        n_miss = min(max(missed - p_missed, 0), len(passed))
        reached_now = passed[:len(passed) - n_miss]
        self.arrivals += [(t, j) for j in reached_now]
        d = status[_ST["arrival_distance"]]
        if reached_now and d > 0.0:       # the latest reached one's (0: a log from before the field)
            self.arrival_distances.append((reached_now[-1], d))
        self.misses += [(j, status[_ST["miss_distance"]]) for j in passed[len(passed) - n_miss:]]
        self._prev = (target, reached, missed)
        self.outliers = int(round(status[_ST["odom_outliers"]]))
        self.circling = self.circling or status[_ST["circling"]] > 0.5
        if complete:
            self.complete = True
            self._parts.clear()
        if len(self._block) >= BLOCK or self.complete:
            self._flush()

    def _flush(self):
        if not self._block:
            return
        a = np.array(self._block, dtype=float)
        self._block = []
        if self.truth_on is None:          # the first block decides: a truth has come, or none will be used
            self.truth_on = bool(self._truth) or self.truth_missing < len(a)   # some step of it had its truth
            if not self.truth_on:
                self.truth_missing = 0
        st = a[:, OFFS[STATE]:OFFS[STATE + 1]].reshape(-1, len(DOFS), len(STATE_FIELDS))
        status = a[:, OFFS[STATUS]:OFFS[STATUS + 1]]
        nav, tau6 = a[:, OFFS[NAV]:OFFS[NAV + 1]], a[:, OFFS[TAU]:OFFS[TAU + 1]]
        self.acc.add(a[:, 0], st[:, :, 0], tau6[:, list(self.effort_columns)], st[:, :, 8],
                     status[:, _ST["cross_track"]], a[:, [4, 5, 3]],          # nav: roll, pitch, depth
                     status[:, _ST["target_waypoint"]] - 1.0, status[:, _ST["complete"]] > 0.5,   # 0-based, as the core
                     nav, a[:, OFFS[TRUTH]:OFFS[TRUTH + 1]] if self.truth_on else None, tau6)
        self.store.add(a)

    def __len__(self):
        return self.acc.n + len(self._block)

    def metrics(self):
        """The run's metrics over every step (not only the kept ones)."""
        self._flush()
        out = self.acc.result(self.arrivals, self.complete, misses=self.misses, outliers=self.outliers,
                              circling=self.circling, arrival_distances=self.arrival_distances)
        if self.truth_on:
            out["truth_missing"] = self.truth_missing
        if self.truth_late:
            out["truth_late"] = self.truth_late
        if self.truth_rejected:
            out["truth_rejected"] = self.truth_rejected
        return out

    @property
    def stride(self):
        return self.store.stride

    def to_result(self):
        """The kept steps as a SimResult (every step unless max_points was given)."""
        self._flush()
        a = self.store.rows()
        n = a.shape[0]
        col = lambda i: a[:, OFFS[i]:OFFS[i + 1]]  # noqa: E731
        nav, status = col(NAV).copy(), col(STATUS)
        st = col(STATE).reshape(n, len(DOFS), len(STATE_FIELDS))
        ref = np.zeros((n, len(REF_FIELDS)))
        ref[:, :WIDTHS[REF]] = col(REF)
        ref[:, 7], ref[:, 8], ref[:, 9] = status[:, 1], status[:, 2], status[:, 0] - 1.0
        ref[:, 10:13] = col(ACC)
        return SimResult(t=nav[:, 0].copy(), nav=nav, nav_true=col(TRUTH).copy(), ref=ref, tau=col(TAU).copy(),
                         error=st[:, :, 0].copy(), s=st[:, :, 1].copy(), d_hat=st[:, :, 2].copy(),
                         B=st[:, :, 3:8].copy(), saturated=st[:, :, 8] > 0.5, arrivals=list(self.arrivals),
                         complete=self.complete, misses=list(self.misses), outliers=self.outliers,
                         circling=self.circling, arrival_distances=list(self.arrival_distances),
                         effort_columns=self.effort_columns, route=self.route)
