"""mcap_rerun: feed a log's odom and guidance/reference (with guidance/accel) through the controller again, offline,
and compare its commands with the recorded cmd_wrench.

This is how to check that a controller change did not change behaviour (the deviation is
at rounding level), or to see what a new controller, or new gains, would have commanded on
a real vehicle's log. The controller is the core's, configured from the parameters stored in
the log (or a params file), with `--set node.param=value` overrides.
"""
import argparse
import json
import sys

import numpy as np
import yaml

from ..core.errors import ConfigError
from ..core.guidance import Reference
from ..core.nav import NavState
from ..core.params import CONTROLLER, read_params_file, validate
from ..core.scenario import make_controller
from .reader import BagReadError, BagStream
from .runlog_io import runlog_from_bag

# every component of the body wrench (FRD), named by the DOF it acts on: a law that flies depth
# through pitch (the REMUS) commands M, which a check of X, Z and N alone never saw
DOF_COLS = {"surge": 0, "sway": 1, "heave": 2, "roll": 3, "pitch": 4, "yaw": 5}


def rerun(bag, params=None, overrides=None, namespace=None):
    """{dof: max |tau_new - tau_recorded| for each wrench component, 'max': ..., 'steps': n, 'tau':
    (n, 6) new commands}. bag: a path (streamed: memory grows with the steps, not the bag's other
    topics) or a read Bag."""
    src = bag if hasattr(bag, "messages") or isinstance(bag, BagStream) else BagStream(bag)
    res = runlog_from_bag(src, namespace, allow_late_start=True).to_result()
    if params is None:
        stored = src.params()
        if stored is None:
            raise ConfigError(f"{src.path}: the log holds no controller parameters; give --params-file")
        params = stored.get("fsmc_controller", {})
    params = validate(CONTROLLER, {**params, **(overrides or {})}, "fsmc_controller")
    ctrl = make_controller(params)
    n = res.t.size
    new = np.array([ctrl.step(NavState(*res.nav[i].tolist()),
                              Reference(res.t[i], *res.ref[i, :7].tolist(), *res.ref[i, 10:13].tolist())).tau
                    for i in range(n)]).reshape(n, 6)
    dev = np.abs(new - res.tau)
    out = {d: float(dev[:, c].max()) if n else 0.0 for d, c in DOF_COLS.items()}
    out["max"] = max(out.values()) if out else 0.0
    out["steps"] = n
    out["tau"] = new
    return out


def _parse_set(items):
    out = {}
    for it in items or []:
        k, _, v = it.partition("=")
        node, _, name = k.partition(".")
        if node != "fsmc_controller" or not name or not _:
            raise ConfigError(f"--set {it!r}: expected fsmc_controller.<param>=<value>")
        out[name] = yaml.safe_load(v)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(prog="mcap_rerun", description=__doc__.split("\n\n")[0])
    ap.add_argument("bag")
    ap.add_argument("--params-file", help="take the controller parameters from this file, not the log")
    ap.add_argument("--set", nargs="*", default=[], help="overrides, e.g. fsmc_controller.heave.k=20.0")
    ap.add_argument("--namespace", default=None)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    try:
        bag = BagStream(a.bag)
        params = read_params_file(a.params_file).get("fsmc_controller", {}) if a.params_file else None
        res = rerun(bag, params, _parse_set(a.set), a.namespace)
    except (BagReadError, ConfigError) as exc:
        print(f"mcap_rerun: error: {exc}", file=sys.stderr)
        return 2
    if bag.damaged:
        print(f"mcap_rerun: warning: {bag.source} is damaged ({bag.problem}); re-ran its readable steps",
              file=sys.stderr)
    res.pop("tau")
    if a.json:
        print(json.dumps(res, indent=2))
    else:
        print(f"{res['steps']} steps re-run; largest deviation from the recorded cmd_wrench: "
              + ", ".join(f"{d} {res[d]:.3g}" for d in DOF_COLS) + f" (max {res['max']:.3g})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
