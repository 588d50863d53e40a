"""The closed loop in the core: plant + LOS guidance + controller at a fixed step, no ROS.

Per step k, in the order the ROS nodes follow in lock-step: the plant reports odometry at
t_k, guidance answers with the reference for t_k, the controller with the wrench for t_k,
and the plant integrates that wrench to t_{k+1}. Logs are preallocated.
"""
import math
from dataclasses import dataclass, field

import numpy as np

from .control import DOFS
from .metrics import run_metrics
from .scenario import Scenario

NAV_FIELDS = ("t", "x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r")
REF_FIELDS = ("psi_d", "r_d", "z_d", "z_dot_d", "u_d", "x_aim", "y_aim", "cross_track", "along_track", "target")


@dataclass
class SimResult:
    t: np.ndarray                 # (K,) s
    nav: np.ndarray               # (K, 13) measured NavState rows (NAV_FIELDS)
    nav_true: np.ndarray          # (K, 13) true state
    ref: np.ndarray               # (K, 10) REF_FIELDS
    tau: np.ndarray               # (K, 6) FRD wrench
    error: np.ndarray             # (K, 3) x~ per DOF (surge, heave, yaw)
    s: np.ndarray                 # (K, 3)
    d_hat: np.ndarray             # (K, 3)
    B: np.ndarray                 # (K, 3, 5)
    saturated: np.ndarray         # (K, 3) bool
    arrivals: list = field(default_factory=list)
    complete: bool = False

    def metrics(self, t_transient=20.0):
        return run_metrics(self.t, self.error, self.tau[:, [0, 2, 5]], self.saturated, self.ref[:, 7],
                           self.arrivals, self.complete, t_transient)


def simulate(scenario: Scenario | None = None, t_max=None, objects=None):
    """Run a scenario until the mission completes or t_max [s] (default: the plant's t_max)."""
    scenario = scenario or Scenario.from_params_file()
    plant, guidance, controller = objects or scenario.build()
    t_max = scenario.plant["t_max"] if t_max is None else t_max
    n = int(math.floor(t_max / plant.dt + 1e-9)) + 1
    nB = len(controller.cfg.centres)
    log = SimResult(np.zeros(n), np.zeros((n, 13)), np.zeros((n, 13)), np.zeros((n, len(REF_FIELDS))),
                    np.zeros((n, 6)), np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3)),
                    np.zeros((n, 3, nB)), np.zeros((n, 3), dtype=bool))
    k = 0
    for k in range(n):
        nav = plant.measure()
        ref = guidance.update(nav)
        out = controller.step(nav, ref)
        log.t[k] = nav.t
        log.nav[k] = nav.as_tuple()
        log.nav_true[k] = plant.true_nav().as_tuple()
        log.ref[k] = [getattr(ref, f) for f in REF_FIELDS]
        log.tau[k] = out.tau
        for i, d in enumerate(DOFS):
            st = out.dofs[d]
            log.error[k, i], log.s[k, i], log.d_hat[k, i] = st.error, st.s, st.d_hat
            log.B[k, i] = st.B
            log.saturated[k, i] = st.saturated
        if ref.complete:
            break
        if k + 1 < n:
            plant.step(out.tau)
    K = k + 1
    for name in ("t", "nav", "nav_true", "ref", "tau", "error", "s", "d_hat", "B", "saturated"):
        setattr(log, name, getattr(log, name)[:K])
    log.arrivals = list(guidance.arrivals)
    log.complete = guidance.complete
    return log
