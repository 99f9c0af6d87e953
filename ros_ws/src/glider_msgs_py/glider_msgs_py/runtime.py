"""Running one node in its own process: the body of every node module's ``main()``."""
from __future__ import annotations

import os
import signal
import sys
from collections.abc import Callable

from .env import apply_ros_env


def run_node(factory: Callable[..., object], args: list[str] | None = None) -> int:
    """Create the node with ``factory()`` and spin it until shutdown; returns an exit code.

    SIGINT and SIGTERM end the node cleanly (``destroy_node`` runs, so a recorder closes its
    bag); further signals during that close are ignored. An exception in a callback is reported
    with the node's name and gives exit code 1.
    """
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor
    from rclpy.signals import SignalHandlerOptions

    apply_ros_env(network=os.environ.get('GLIDER_NETWORK') == '1')
    # A signal only sets a flag, checked between callbacks: rclpy's own handlers shut the
    # context down (or raise KeyboardInterrupt) in the middle of a callback, which then fails
    # to publish and logs an error to a /rosout that is already gone.
    rclpy.init(args=args if args is not None else sys.argv,
               signal_handler_options=SignalHandlerOptions.NO)
    stop: list[int] = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, _frame: stop.append(signum))
    node = factory()
    executor = EventsExecutor()
    executor.add_node(node)
    code = 0
    try:
        # EventsExecutor.spin() does not return when the context shuts down: poll instead
        while rclpy.ok() and not stop:
            executor.spin_once(timeout_sec=0.2)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception as exc:  # report which node failed, then exit non-zero
        print(f'node {node.get_name()} failed: {exc!r}', file=sys.stderr)
        code = 1
    finally:
        # a second Ctrl-C (a terminal signals the whole process group, then the supervisor
        # stops its children) must not interrupt the clean close (the recorder's bag)
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        executor.remove_node(node)
        node.destroy_node()
        rclpy.try_shutdown()
    return code
