"""Starting, watching and stopping a node set: all nodes in one process, or one per node.

The supervisor process always hosts the clock owner (so it sees sim time for the progress bar
and decides when the run ends). With ``processes='per-node'`` every other node runs in its own
process (``python -m glider_msgs_py.launch_node NAME``) with its log in ``logs/NAME.log``; a
child that exits early ends the run with an error naming it. Ctrl-C and SIGTERM stop the run
cleanly: every node is destroyed, so the recorder closes the bag.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .env import ros_env
from .progress import ProgressBar
from .topics import CLOCK


@dataclass
class RunResult:
    """Outcome of a run: exit code 0 = finished; error names what went wrong."""

    exit_code: int
    sim_s: float
    wall_s: float
    error: str | None = None
    interrupted: str | None = None
    nodes: list[str] = field(default_factory=list)

    @property
    def rtf(self) -> float:
        """Real-time factor of the run."""
        return self.sim_s / self.wall_s if self.wall_s > 0 else 0.0


class _Interrupt:
    """Turns SIGINT/SIGTERM into a flag the supervision loop checks."""

    def __init__(self) -> None:
        self.signal: str | None = None
        self._old: dict[int, Any] = {}

    def __enter__(self) -> '_Interrupt':
        for sig in (signal.SIGINT, signal.SIGTERM):
            self._old[sig] = signal.signal(sig, self._handle)
        return self

    def _handle(self, signum: int, _frame: Any) -> None:
        self.signal = signal.Signals(signum).name

    def __exit__(self, *exc: Any) -> None:
        for sig, old in self._old.items():
            signal.signal(sig, old)


def _exit_code_for(sig: str | None) -> int:
    return {'SIGINT': 130, 'SIGTERM': 143}.get(sig or '', 1)


def run_node_set(node_names: list[str], params_file: Path, *, processes: str = 'one',
                 ros_args: list[str] | None = None, network: bool = False,
                 domain_id: int | None = None, log_dir: Path | None = None,
                 progress: bool = True) -> RunResult:
    """Run the node set to the end of its duration (or the first failure)."""
    env = ros_env(network=network, domain_id=domain_id)
    for key in ('ROS_AUTOMATIC_DISCOVERY_RANGE', 'FASTDDS_BUILTIN_TRANSPORTS', 'RMW_IMPLEMENTATION'):
        os.environ[key] = env[key]
    if not network:
        os.environ.pop('ROS_STATIC_PEERS', None)
    import rclpy
    from rclpy.context import Context
    from rclpy.experimental import EventsExecutor
    from rclpy.signals import SignalHandlerOptions

    from .clock_node import ClockOwner
    from .node_set import node_class, split_spec

    ros_args = list(ros_args or [])
    rcl_args = ['run_mission', '--ros-args', '--params-file', str(params_file), *ros_args]
    ctx = Context()
    rclpy.init(args=rcl_args, context=ctx, signal_handler_options=SignalHandlerOptions.NO,
               domain_id=int(env.get('ROS_DOMAIN_ID', '0')))
    executor = EventsExecutor(context=ctx)
    nodes: list[Any] = []
    children: dict[str, subprocess.Popen] = {}
    logs: dict[str, Any] = {}
    error: str | None = None
    clock = None
    wall0 = time.monotonic()
    with _Interrupt() as interrupt:
        try:
            clock = ClockOwner(context=ctx, node_name=CLOCK)
            executor.add_node(clock)
            if processes == 'per-node':
                log_dir = log_dir or params_file.parent / 'logs'
                log_dir.mkdir(parents=True, exist_ok=True)
                for spec in node_names:
                    name = split_spec(spec)[0]
                    logs[name] = open(log_dir / f'{name}.log', 'w')
                    children[name] = subprocess.Popen(
                        [sys.executable, '-m', 'glider_msgs_py.launch_node', spec, '--ros-args',
                         '--params-file', str(params_file), *ros_args],
                        env=env, stdout=logs[name], stderr=subprocess.STDOUT)
            else:
                for spec in node_names:
                    node = node_class(spec)(context=ctx)
                    nodes.append(node)
                    executor.add_node(node)
            bar = ProgressBar(clock.duration_ns / 1e9) if progress else None
            while not clock.finished and not clock.failure and interrupt.signal is None:
                executor.spin_once(timeout_sec=0.05)
                for name, child in children.items():
                    code = child.poll()
                    if code is not None:
                        raise RuntimeError(f'node {name} (pid {child.pid}) exited with code {code} '
                                           f'at t={clock.sim_time_s:.1f} s; its log: {log_dir / (name + ".log")}'
                                           f'{_tail(log_dir / (name + ".log"))}')
                if bar is not None:
                    bar.update(clock.sim_time_s)
            if clock.failure:
                error = clock.failure
            if bar is not None:
                bar.close(clock.sim_time_s)
            # let the last messages of the final tick reach the recorder
            drain_until = time.monotonic() + 0.3
            while time.monotonic() < drain_until and not children:
                executor.spin_once(timeout_sec=0.02)
        except Exception as exc:  # a node raised in a callback, or a child died
            error = f'{exc}' if isinstance(exc, RuntimeError) else f'{type(exc).__name__}: {exc}'
        finally:
            sim_s = clock.sim_time_s if clock is not None else 0.0
            _stop_children(children)
            for f in logs.values():
                f.close()
            for node in reversed(nodes):
                try:
                    executor.remove_node(node)
                    node.destroy_node()
                except Exception as exc:  # keep closing the others (the recorder above all)
                    print(f'warning: destroying node {node.get_name()}: {exc}', file=sys.stderr)
            if clock is not None:
                clock.destroy_node()
            rclpy.try_shutdown(context=ctx)
    wall = time.monotonic() - wall0
    if interrupt.signal:
        return RunResult(_exit_code_for(interrupt.signal), sim_s, wall, error, interrupt.signal, node_names)
    return RunResult(1 if error else 0, sim_s, wall, error, None, node_names)


def _tail(path: Path, lines: int = 15) -> str:
    try:
        text = path.read_text().strip().splitlines()[-lines:]
    except OSError:
        return ''
    return ('\n    ' + '\n    '.join(text)) if text else ''


def _stop_children(children: dict[str, subprocess.Popen], timeout_s: float = 10.0) -> None:
    """SIGINT every child (clean shutdown, the recorder closes its bag), then escalate."""
    for child in children.values():
        if child.poll() is None:
            child.send_signal(signal.SIGINT)
    deadline = time.monotonic() + timeout_s
    for name, child in children.items():
        try:
            child.wait(timeout=max(0.1, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            print(f'supervisor: node {name} (pid {child.pid}) still running {timeout_s:g} s after '
                  'SIGINT: SIGTERM', file=sys.stderr, flush=True)
            child.terminate()
            try:
                child.wait(timeout=3.0)
            except subprocess.TimeoutExpired:
                print(f'supervisor: node {name} (pid {child.pid}) still running: SIGKILL',
                      file=sys.stderr, flush=True)
                child.kill()
                child.wait()
