"""Running nodes: executor choice and a console-script main with clean start-up errors."""
import sys

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

from ..core.errors import ConfigError


def make_executor(kind="auto", context=None):
    """`events`: rclpy's EventsExecutor (about 5x faster here; no guard conditions, which these
    nodes do not use); `single`: SingleThreadedExecutor, the portable fallback; `auto`: events
    when this rclpy ships it."""
    if kind in ("auto", "events"):
        try:
            from rclpy.experimental.events_executor import EventsExecutor
            return EventsExecutor(context=context)
        except (ImportError, AttributeError, RuntimeError):
            if kind == "events":
                raise
    return SingleThreadedExecutor(context=context)


def main_for(node_cls, prog, args=None):
    """Console-script body: init, build the node (a ConfigError exits 2 with its message), spin
    until SIGINT/SIGTERM, shut down cleanly."""
    rclpy.init(args=args if args is not None else sys.argv)
    try:
        try:
            node = node_cls()
        except ConfigError as exc:
            print(f"{prog}: error: {exc}", file=sys.stderr)
            return 2
        executor = make_executor()
        executor.add_node(node)
        try:
            executor.spin()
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
