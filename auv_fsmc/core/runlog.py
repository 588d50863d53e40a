"""Assemble a run from recorded messages (already translated to core types) into a SimResult.

Records arrive per topic, keyed by their stamp; a step is complete when odometry, reference,
guidance status, command and controller state with the same stamp are all there. The same
path serves a live mission (mission_runner) and a recorded MCAP log (the report), so a
run's metrics are computed one way only.
"""
import numpy as np

from .control import DOFS
from .simulator import REF_FIELDS, SimResult

STATE_FIELDS = ("error", "s", "d_hat", "B1", "B2", "B3", "B4", "B5", "saturated", "tau")
STATUS_FIELDS = ("target_waypoint", "cross_track", "along_track_to_go", "complete")


class RunLog:
    def __init__(self):
        self.nav, self.ref, self.status, self.tau, self.state = {}, {}, {}, {}, {}

    def add_nav(self, key, nav):
        self.nav.setdefault(key, nav)

    def add_ref(self, key, ref):
        self.ref.setdefault(key, ref)

    def add_status(self, key, values):
        """values in STATUS_FIELDS order: 1-based target waypoint number, e [m], to go [m], complete (0/1)."""
        self.status.setdefault(key, tuple(values))

    def add_tau(self, key, tau6):
        self.tau.setdefault(key, tuple(tau6))   # lock-step: the plant applies the first one for its stamp

    def add_state(self, key, values):
        self.state.setdefault(key, tuple(values))

    def steps(self):
        """Stamps of the complete steps, up to the first one that reports the mission complete
        (where the core simulator stops too)."""
        keys = sorted(set(self.nav) & set(self.ref) & set(self.status) & set(self.tau) & set(self.state))
        for i, k in enumerate(keys):
            if self.status[k][3] > 0.5:
                return keys[:i + 1]
        return keys

    def __len__(self):
        return len(self.steps())

    def to_result(self):
        keys = self.steps()
        n, nf = len(keys), len(STATE_FIELDS)
        nav = np.array([self.nav[k].as_tuple() for k in keys]).reshape(n, 13)
        st = np.array([self.state[k] for k in keys], dtype=float).reshape(n, len(DOFS), nf)
        status = np.array([self.status[k] for k in keys], dtype=float).reshape(n, 4)
        ref = np.zeros((n, len(REF_FIELDS)))
        for i, k in enumerate(keys):
            r = self.ref[k]
            ref[i, :7] = (r.psi_d, r.r_d, r.z_d, r.z_dot_d, r.u_d, r.x_aim, r.y_aim)
        ref[:, 7], ref[:, 8], ref[:, 9] = status[:, 1], status[:, 2], status[:, 0] - 1.0
        arrivals, prev, complete = [], None, False
        for i in range(n):
            target = int(round(status[i, 0])) - 1
            if prev is not None and target > prev:
                arrivals += [(nav[i, 0], j) for j in range(prev, target)]
            if status[i, 3] > 0.5 and not complete:
                complete = True
                arrivals.append((nav[i, 0], target))
            prev = target
        return SimResult(t=nav[:, 0].copy(), nav=nav, nav_true=nav.copy(), ref=ref,
                         tau=np.array([self.tau[k] for k in keys], dtype=float).reshape(n, 6),
                         error=st[:, :, 0], s=st[:, :, 1], d_hat=st[:, :, 2], B=st[:, :, 3:8],
                         saturated=st[:, :, 8] > 0.5, arrivals=arrivals, complete=complete)
