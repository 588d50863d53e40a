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
import yaml
from rclpy.parameter import Parameter

from ..core.errors import ConfigError
from ..core.metrics import format_table
from ..core.params import read_params_file
from ..core.paths import default_params_file
from . import qos
from .fsmc_controller import FsmcControllerNode
from .los_guidance import LosGuidanceNode
from .plant_sim import PlantSim
from .run_recorder import RunRecorder
from .runtime import build_node, init_or_explain, make_executor


def _overrides(pairs):
    return [Parameter(k, value=v) for k, v in pairs.items()]


# what a run records: topic -> (type, the QoS its publisher offers)
RECORDED = {"odom": ("nav_msgs/msg/Odometry", qos.DATA),
            "guidance/reference": ("nav_msgs/msg/Odometry", qos.DATA),
            "guidance/status": ("sensor_msgs/msg/JointState", qos.DATA),
            "guidance/path": ("nav_msgs/msg/Path", qos.LATCHED),
            "guidance/waypoints": ("visualization_msgs/msg/MarkerArray", qos.LATCHED),
            "cmd_wrench": ("geometry_msgs/msg/WrenchStamped", qos.DATA),
            "controller/state": ("sensor_msgs/msg/JointState", qos.DATA),
            "/clock": ("rosgraph_msgs/msg/Clock", qos.CLOCK)}


class Mission:
    """The three nodes in one context and executor, with the MCAP recorder (record=path) or,
    without recording, an in-memory RunRecorder."""

    def __init__(self, params_file=None, overrides=None, context=None, executor="auto", namespace="",
                 record=None):
        params_file = Path(params_file or default_params_file())
        read_params_file(params_file)  # a clear error for a missing or malformed file
        overrides = overrides or {}
        self.context = context
        if context is None or not context.ok():
            raise RuntimeError("Mission needs an initialised rclpy context")
        common = dict(context=context, namespace=namespace,
                      cli_args=["--ros-args", "--params-file", str(params_file)])
        self.nodes = []
        self.bag = None
        self.recording = record is not None
        try:
            if record is not None:
                from ..recording.recorder_node import McapRecorder
                # first, so that it is subscribed before anything is published; log time = sim time
                self.recorder = self._add(McapRecorder(
                    output=record, topic_types=RECORDED, time_source=lambda: self.plant.t_ns,
                    message_info=False, context=context, namespace=namespace,
                    parameter_overrides=[Parameter("discovery_period", value=3600.0)]))
            self.plant = self._add(build_node(PlantSim, parameter_overrides=_overrides(
                overrides.get("plant_sim", {})), **common))
            self.plant.hold = True
            self.guidance = self._add(build_node(LosGuidanceNode, parameter_overrides=_overrides(
                overrides.get("los_guidance", {})), **common))
            self.controller = self._add(build_node(FsmcControllerNode, parameter_overrides=_overrides(
                overrides.get("fsmc_controller", {})), **common))
            if record is None:
                self.recorder = self._add(RunRecorder(context=context, namespace=namespace))
            else:
                self.recorder.writer.add_metadata("auv_fsmc/params", {"yaml": yaml.safe_dump(
                    {"plant_sim": self.plant.p, "los_guidance": self.guidance.p,
                     "fsmc_controller": self.controller.p}, sort_keys=False)})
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

    def _matched(self):
        """Every publisher of the three nodes has its subscribers (and the recorder) matched."""
        need = {self.plant.pub_odom: 3, self.guidance.pub_ref: 2, self.guidance.pub_status: 1,
                self.controller.pub_cmd: 2, self.controller.pub_state: 1}
        if self.recording:
            need.update({self.plant.pub_clock: 1, self.guidance.pub_path: 1, self.guidance.pub_markers: 1})
        return all(p.get_subscription_count() >= n for p, n in need.items())

    def run(self, wall_limit=None, progress=None):
        """Spin until the mission completes, the plant reaches t_max, or wall_limit seconds pass.
        Returns the run as a SimResult (read back from the MCAP file when recording)."""
        t0 = time.monotonic()
        while not self._matched() and time.monotonic() - t0 < 10.0:
            self.executor.spin_once(timeout_sec=0.01)
        self.plant.hold = False
        t_start = time.monotonic()
        last = -1.0
        while not self.done() and self.context.ok():
            self.executor.spin_once(timeout_sec=0.05)
            if progress is not None and self.plant.plant.t - last >= 1.0:
                last = self.plant.plant.t
                progress(self.plant.plant.t)
            if wall_limit is not None and time.monotonic() - t0 > wall_limit:
                break
        # let the last step's messages (up to the controller's answer) reach the recorder
        end = time.monotonic() + 1.0
        while time.monotonic() < end:
            if self.recording:
                if all(self.recorder.writer.counts[t] >= n for t, n in self._published().items()):
                    break
            elif self.guidance.last_stamp_ns is None or self.guidance.last_stamp_ns in self.recorder.log.steps():
                break
            self.executor.spin_once(timeout_sec=0.02)
        self.loop_wall = time.monotonic() - t_start   # the mission itself, without reading the log back
        if self.recording:
            from ..recording.reader import read_bag
            from ..recording.runlog_io import runlog_from_bag
            self.recorder.close()
            self.bag = read_bag(self.recorder.path)
            return runlog_from_bag(self.bag).to_result()
        return self.recorder.log.to_result()

    def _published(self):
        """Messages published so far per fully qualified topic, by the three nodes."""
        out = {}
        for n in (self.plant, self.guidance, self.controller):
            for t, c in n.published.items():
                out[t] = out.get(t, 0) + c
        return out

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
    ap.add_argument("--no-record", action="store_true", help="do not record an MCAP bag (no report figures)")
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
            bag = None if args.no_record else out / "bag" / "bag_0.mcap"
            mission = Mission(args.params_file, ov, context=context, executor=args.executor, record=bag)
        except (ConfigError, RuntimeError) as exc:
            print(f"mission_runner: error: {exc}", file=sys.stderr)
            return 2
        t_max = mission.plant.p["t_max"]
        bar = None
        if not args.quiet:
            from tqdm import tqdm
            bar = tqdm(total=round(t_max), unit="sim s", desc="mission", leave=False)
        tick = (lambda t: bar.update(round(t) - bar.n)) if bar else None
        try:
            result = mission.run(wall_limit=args.wall_limit, progress=tick)
        except KeyboardInterrupt:
            print("mission_runner: interrupted", file=sys.stderr)
            return 130
        finally:
            if bar:
                bar.close()
            mission.destroy()
        wall = getattr(mission, "loop_wall", float("nan"))
        p = mission.plant.p
        metrics = result.metrics()
        print(f"{p['model']} model, disturbance {p['disturbance']}, mode {mission.controller.p['mode']}: "
              f"{metrics['duration']:.1f} s simulated in {wall:.1f} s wall "
              f"({metrics['duration'] / max(wall, 1e-9):.0f}x real time)")
        out.mkdir(parents=True, exist_ok=True)
        if mission.bag is not None:
            from ..recording.report import write_report
            files = write_report([mission.bag], out / "report", quiet=args.quiet)
            print(format_table(metrics))
            print(f"\nrecorded: {mission.bag.path} ({sum(mission.bag.counts().values())} messages)")
            print(f"report:   {files['markdown']} (figures and metrics.json beside it)")
        else:
            metrics["wall_time_s"] = wall
            (out / "metrics.json").write_text(json.dumps(metrics, indent=2))
            (out / "metrics.md").write_text(format_table(metrics) + "\n")
            print(format_table(metrics))
            print(f"\nmetrics: {out / 'metrics.md'} and {out / 'metrics.json'}")
        return 0 if result.complete else 1
    finally:
        rclpy.try_shutdown(context=context)


if __name__ == "__main__":
    sys.exit(main())
