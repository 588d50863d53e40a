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

from ..core import kernels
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


STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


def stop_on_signals(grace=None):
    """SIGINT/SIGTERM shut rclpy down from a thread of their own: the interpreter's C-level handler writes the
    signal's number to a wakeup socket from whichever thread the kernel interrupts, and a daemon thread that waits
    on that socket calls rclpy.try_shutdown; the spin loop then ends within its 0.1 s timeout (a Python-level
    handler runs only when the main thread gets back to bytecode). grace [s]: if the process is still alive that
    long after the signal, faulthandler's watchdog, a C thread that needs no GIL, prints every thread's stack and
    exits with code 1 (a stop that hangs says where, and ends; the known hang, rcl_node_fini busy-waiting with the
    GIL held, is avoided by exit_without_teardown). Call from the main thread, after rclpy.init (whose own
    handlers it replaces)."""
    import socket
    import threading
    r, w = socket.socketpair()
    w.setblocking(False)
    _WAKEUP.extend((r, w))          # kept open for the process's life
    signal.set_wakeup_fd(w.fileno(), warn_on_full_buffer=False)
    hold_stop_signals()

    def wait():
        try:
            got = r.recv(1)
            sig = got[0] if got else signal.SIGINT
            if grace is not None:
                import faulthandler
                faulthandler.dump_traceback_later(grace, exit=True, file=sys.__stderr__)
                say(f"[{os.path.basename(sys.argv[0])}] {signal.Signals(sig).name}: stopping (stacks and exit code 1 "
                    f"if still running in {grace:g} s)")
        finally:
            # whatever happened above (a reader of our output that is gone: the print raised BrokenPipeError, and
            # the node never stopped, seen), the node stops
            rclpy.try_shutdown()
    threading.Thread(target=wait, daemon=True, name="stop-signals").start()


_WAKEUP = []


def hold_stop_signals():
    """Python's C-level handler on SIGINT and SIGTERM (its Python-level part has nothing to do: the wakeup socket
    carries the signal), and both unblocked in this thread. A blocked mask survives exec, so a node started by a
    parent that blocks them (a supervisor, a fork from a thread that had them blocked) would never receive them;
    and a library may install its own handler later. main_for's loop calls this again once a second (seen: a
    restarted controller deaf to SIGINT in CI runs, its signal thread never woken, cause not found). Main thread
    only."""
    for sig in STOP_SIGNALS:
        signal.signal(sig, _ignore)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)


def _ignore(_signum, _frame):
    pass


def say(text):
    """text as a line on stderr, flushed; nothing when no one reads it any more (the pipe to a supervisor or a
    terminal that has gone: BrokenPipeError), as a node that stops must not fail on its last words."""
    try:
        print(text, file=sys.__stderr__, flush=True)
    except (BrokenPipeError, ValueError):    # ValueError: stderr closed
        pass


def main_for(node_cls, prog, args=None, stop_grace=10.0):
    """Console-script body: init, build the node (a ConfigError exits 2 with its message), spin
    until SIGINT/SIGTERM, shut down cleanly (stop_on_signals; stop_grace None: never forced)."""
    argv = args if args is not None else sys.argv
    stray = stray_arguments(argv[1:])
    if stray:
        print(f"{prog}: error: unrecognized arguments: {' '.join(stray)} (ROS arguments go after --ros-args)",
              file=sys.stderr)
        return 2
    if not init_or_explain(prog, args):
        return 2
    stop_on_signals(stop_grace)
    try:
        try:
            node = build_node(node_cls)
        except (ConfigError, kernels.KernelChoiceError) as exc:    # a bad AUV_FSMC_KERNELS too (6-DOF model)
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
            # steady-clock timers nor returns on SIGINT; the loop ends when the signal thread
            # (stop_on_signals) shuts the context down.
            held = time.monotonic()
            while rclpy.ok():
                if time.monotonic() - held > 1.0:
                    held = time.monotonic()
                    hold_stop_signals()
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
        rclpy.try_shutdown()
        exit_without_teardown(0)
    finally:
        rclpy.try_shutdown()


def exit_without_teardown(code):
    """End the process now, its output flushed, without destroying the node or finalising the interpreter.
    The node's work is done (on_exit has run: the recorder's files are closed); what is left is the
    middleware's teardown, and a fresh-clone CI run caught plant_sim 8 minutes after SIGINT in
    Node.destroy_node's rcl_node_fini, busy-waiting with the GIL held (the "node not exiting within 30 s"
    of about one CI run in five). Peers drop the node by its DDS lease, as after a kill."""
    import ctypes
    for f in (sys.stdout, sys.stderr):
        try:
            f.flush()
        except (BrokenPipeError, ValueError):   # no one reads our output any more: nothing to flush it to
            pass
    try:
        ctypes.CDLL(None).fflush(None)      # rcutils' log lines, when they go to a buffered C stdout
    except (OSError, AttributeError):
        pass
    os._exit(code)
