"""mission_runner: the paper's mission (or any params file) through the three nodes in one process.

Composes plant_sim, los_guidance and fsmc_controller with one executor, runs until the
mission completes or the time limit passes, shows progress, prints the run's metrics and
writes them under --out.
"""
import argparse
import json
import sys
import time
from datetime import datetime
from pathlib import Path

import rclpy
from rclpy.parameter import Parameter

from ..core.errors import ConfigError
from ..core.metrics import format_table
from ..core.params import read_params_file
from ..core.paths import default_params_file
from .fsmc_controller import FsmcControllerNode
from .los_guidance import LosGuidanceNode
from .plant_sim import PlantSim
from .run_recorder import RunRecorder
from .runtime import init_or_explain, make_executor


def _overrides(pairs):
    return [Parameter(k, value=v) for k, v in pairs.items()]


class Mission:
    """The three nodes (and a RunRecorder) in one context and executor."""

    def __init__(self, params_file=None, overrides=None, context=None, executor="auto", namespace=""):
        params_file = Path(params_file or default_params_file())
        read_params_file(params_file)  # a clear error for a missing or malformed file
        overrides = overrides or {}
        self.context = context
        if context is None or not context.ok():
            raise RuntimeError("Mission needs an initialised rclpy context")
        common = dict(context=context, namespace=namespace,
                      cli_args=["--ros-args", "--params-file", str(params_file)])
        self.nodes = []
        try:
            self.plant = self._add(PlantSim(parameter_overrides=_overrides(overrides.get("plant_sim", {})), **common))
            self.guidance = self._add(LosGuidanceNode(
                parameter_overrides=_overrides(overrides.get("los_guidance", {})), **common))
            self.controller = self._add(FsmcControllerNode(
                parameter_overrides=_overrides(overrides.get("fsmc_controller", {})), **common))
            self.recorder = self._add(RunRecorder(context=context, namespace=namespace))
        except Exception:
            self.destroy()
            raise
        self.executor = make_executor(executor, context=context)
        for n in self.nodes:
            self.executor.add_node(n)

    def _add(self, node):
        self.nodes.append(node)
        return node

    def done(self):
        return self.guidance.complete or self.plant.finished

    def run(self, wall_limit=None, progress=None):
        """Spin until the mission completes, the plant reaches t_max, or wall_limit seconds pass."""
        t0 = time.monotonic()
        last = -1.0
        while not self.done() and self.context.ok():
            self.executor.spin_once(timeout_sec=0.05)
            if progress is not None and self.plant.plant.t - last >= 1.0:
                last = self.plant.plant.t
                progress(self.plant.plant.t)
            if wall_limit is not None and time.monotonic() - t0 > wall_limit:
                break
        # let the last step's messages (up to the controller's answer) reach the recorder
        last = self.guidance.last_stamp_ns
        end = time.monotonic() + 1.0
        while last is not None and last not in self.recorder.log.steps() and time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.02)
        return self.recorder.log.to_result()

    def destroy(self):
        ex = getattr(self, "executor", None)
        if ex is not None:
            ex.shutdown()
        for n in self.nodes:
            n.destroy_node()
        self.nodes = []


def main(argv=None):
    ap = argparse.ArgumentParser(prog="mission_runner", description=__doc__.split("\n\n")[0])
    ap.add_argument("--params-file", default=None, help="ROS 2 params file (default: the paper's scenario)")
    ap.add_argument("--out", default=None, help="output directory (default runs/<time stamp>)")
    ap.add_argument("--mode", choices=("smc_sign", "smc_tanh", "fsmc"), help="controller mode override")
    ap.add_argument("--disturbance", choices=("none", "paper"), help="plant disturbance override")
    ap.add_argument("--model", choices=("paper", "fossen6dof"), help="plant model override")
    ap.add_argument("--executor", choices=("auto", "events", "single"), default="auto")
    ap.add_argument("--wall-limit", type=float, default=600.0, help="give up after this many wall seconds")
    ap.add_argument("--quiet", action="store_true", help="no progress bar")
    args, ros_args = ap.parse_known_args(argv)
    ov = {"plant_sim": {}, "fsmc_controller": {}}
    if args.mode:
        ov["fsmc_controller"]["mode"] = args.mode
    if args.disturbance:
        ov["plant_sim"]["disturbance"] = args.disturbance
    if args.model:
        ov["plant_sim"]["model"] = args.model
    out = Path(args.out or Path("runs") / datetime.now().strftime("%Y%m%d-%H%M%S"))
    context = rclpy.Context()
    if not init_or_explain("mission_runner", ros_args, context):
        return 2
    try:
        try:
            mission = Mission(args.params_file, ov, context=context, executor=args.executor)
        except (ConfigError, RuntimeError) as exc:
            print(f"mission_runner: error: {exc}", file=sys.stderr)
            return 2
        t_max = mission.plant.p["t_max"]
        bar = None
        if not args.quiet:
            from tqdm import tqdm
            bar = tqdm(total=round(t_max), unit="sim s", desc="mission", leave=False)
        tick = (lambda t: bar.update(round(t) - bar.n)) if bar else None
        wall0 = time.perf_counter()
        try:
            result = mission.run(wall_limit=args.wall_limit, progress=tick)
        except KeyboardInterrupt:
            print("mission_runner: interrupted", file=sys.stderr)
            return 130
        finally:
            if bar:
                bar.close()
            wall = time.perf_counter() - wall0
            mission.destroy()
        metrics = result.metrics()
        metrics["wall_time_s"] = wall
        out.mkdir(parents=True, exist_ok=True)
        (out / "metrics.json").write_text(json.dumps(metrics, indent=2))
        table = format_table(metrics)
        (out / "metrics.md").write_text(table + "\n")
        p = mission.plant.p
        print(f"{p['model']} model, disturbance {p['disturbance']}, mode {mission.controller.p['mode']}: "
              f"{metrics['duration']:.1f} s simulated in {wall:.1f} s wall "
              f"({metrics['duration'] / max(wall, 1e-9):.0f}x real time)")
        print(table)
        print(f"\nmetrics: {out / 'metrics.md'} and {out / 'metrics.json'}")
        return 0 if result.complete else 1
    finally:
        rclpy.try_shutdown(context=context)


if __name__ == "__main__":
    sys.exit(main())
