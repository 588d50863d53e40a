"""Running nodes: executor choice and a console-script main with clean start-up errors."""
import gc
import io
import os
import signal
import sys
import time

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

from rclpy.exceptions import ParameterException

from ..core.errors import ConfigError
from .ros_params import note_process_args


def publish(node, pub, msg):
    """pub.publish(msg); False, and nothing sent, once the node's context is shut down (SIGINT
    mid-callback: a message after shutdown is dropped, not a traceback)."""
    try:
        pub.publish(msg)
        return True
    except Exception:
        if node.context.ok():
            raise
        return False


def make_executor(kind=None, context=None):
    """`events`: rclpy's EventsExecutor (about 5x faster here; no guard conditions, which these
    nodes do not use); `single`: SingleThreadedExecutor, the portable fallback; `auto`: events
    when this rclpy ships it. Default: $AUV_FSMC_EXECUTOR, else auto."""
    kind = kind or os.environ.get("AUV_FSMC_EXECUTOR", "auto")
    if kind in ("auto", "events"):
        try:
            from rclpy.experimental.events_executor import EventsExecutor
            try:
                return EventsExecutor(context=context)
            except io.UnsupportedOperation:
                # it enables faulthandler on sys.stderr, which must then be a real file (not so
                # under a notebook or pytest's capsys): give it the process's own stderr
                saved, sys.stderr = sys.stderr, sys.__stderr__
                try:
                    return EventsExecutor(context=context)
                finally:
                    sys.stderr = saved
        except (ImportError, AttributeError, RuntimeError):
            if kind == "events":
                raise
    return SingleThreadedExecutor(context=context)


def stray_arguments(args):
    """The arguments before `--ros-args`: rcl drops them without a word (`plant_sim -p dt:=0`
    would run with dt 0.1), so the package's programs refuse them. args: what is left after the
    program's own options (no program name)."""
    args = list(args)
    return args[:args.index("--ros-args")] if "--ros-args" in args else args


def init_or_explain(prog, args=None, context=None, domain_id=None):
    """rclpy.init, turning rcl's start-up failures (an unreadable or malformed --params-file,
    bad --ros-args) into one line on stderr; returns False then."""
    args = args if args is not None else sys.argv
    try:
        rclpy.init(args=args, context=context, domain_id=domain_id)
        note_process_args(args)
        return True
    except Exception as exc:  # rcl raises RCLError, a RuntimeError subclass, from C
        print(f"{prog}: error: cannot start: {str(exc).splitlines()[0]}", file=sys.stderr)
        return False


def build_node(node_cls, **kwargs):
    """node_cls(**kwargs), with rclpy's own parameter errors (a params file giving
    use_sim_time: "yes") as a ConfigError that names the parameter."""
    try:
        return node_cls(**kwargs)
    except ParameterException as exc:
        raise ConfigError(f"bad parameter: {exc}") from None


def main_for(node_cls, prog, args=None):
    """Console-script body: init, build the node (a ConfigError exits 2 with its message), spin
    until SIGINT/SIGTERM, shut down cleanly."""
    argv = args if args is not None else sys.argv
    stray = stray_arguments(argv[1:])
    if stray:
        print(f"{prog}: error: unrecognized arguments: {' '.join(stray)} (ROS arguments go after --ros-args)",
              file=sys.stderr)
        return 2
    if not init_or_explain(prog, args):
        return 2
    # SIGINT/SIGTERM end the spin loop from Python too: in a full test run a restarted
    # fsmc_controller sat in EventsExecutor.spin_once with its context still up after SIGINT (rclpy's
    # own handler did not shut it down); a Python handler runs between the 0.1 s spins and always does
    def _stop(_signum, _frame):
        rclpy.try_shutdown()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, _stop)
    try:
        try:
            node = build_node(node_cls)
        except ConfigError as exc:
            print(f"{prog}: error: {exc}", file=sys.stderr)
            return 2
        executor = make_executor()
        executor.add_node(node)
        # Start-up made the objects that live as long as the node (rclpy, messages, parameters):
        # freeze them, so the collector's full passes no longer walk them mid-mission (pauses
        # that cost a real-time step its deadline).
        gc.collect()
        gc.freeze()
        try:
            # spin_once in a loop, not spin(): this rclpy's EventsExecutor.spin() neither fires
            # steady-clock timers nor returns on SIGINT; the loop ends when rclpy's signal
            # handler shuts the context down.
            while rclpy.ok():
                try:
                    executor.spin_once(timeout_sec=0.1)
                except Exception:
                    # SIGINT shut the context down while a callback was publishing, or the
                    # EventsExecutor failed to hand a message to a callback as the signal arrived
                    # ("Unable to convert call argument '0'", seen once under load): a clean stop
                    # if the context goes down within a moment; any other error is raised
                    for _ in range(10):
                        if not rclpy.ok():
                            break
                        time.sleep(0.01)
                    else:
                        raise
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
        finally:
            if hasattr(node, "on_exit"):
                node.on_exit()
            executor.shutdown()
            node.destroy_node()
        return 0
    finally:
        rclpy.try_shutdown()
