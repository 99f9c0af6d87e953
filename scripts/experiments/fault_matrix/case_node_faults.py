"""Behaviour 4, node faults and shutdown: a node killed mid-run, Ctrl-C / SIGINT, SIGTERM, and
SIGKILL of the whole run.

Every case starts ``scripts/run_mission.py`` as a user would (its own process group, its own
domain id), follows the sim time it reached from this process (a /clock listener on its
domain), and acts once the run is ``ACT_AT_S`` into the mission:

- ``kill NODE``: SIGKILL of one node's process (``--processes per-node``). Expected: the run
  stops with an error naming the node, exit 1, the bag closed cleanly (metadata.yaml) and
  complete up to where it stopped; ``figures['stop_wall_s']`` is the time from the kill to the
  exit. The recorder is the exception: killed, it cannot close its bag; the bag must still be
  readable up to its last flush.
- ``SIGINT``/``SIGTERM`` to run_mission.py (one process, and per node), ``Ctrl-C`` (SIGINT to
  the whole process group, as a terminal sends it, per node): exit 130/143, a complete bag.
- ``SIGKILL`` of the whole process group: no clean close; the bag must read back (the
  project's reader, as ``scripts/evaluate.py`` does) up to a few seconds before the kill; the
  data lost is the sim time between the kill and the last recorded stamp.
"""
from __future__ import annotations

import os
import shutil
import signal
import time
from pathlib import Path
from typing import Any

from fm_bag import completeness
from fm_runner import ClockListener, Watcher, kill_group, mission_file, node_pid, start
from fm_table import Row

GROUP = '4 node faults and shutdown'
ACT_AT_S = 60.0
DURATION_S = 3600.0
FLUSH_PERIOD_S = 2.0   # the recorder's default flush_period_s
GLIDER_NODES = ['glider_plant', 'imu_sensor', 'pressure_sensor', 'gps_sensor', 'dead_reckoning',
                'guidance', 'autopilot']
USV_NODES = ['usv_plant', 'usv_navigation', 'acoustic_positioning', 'target_estimator',
             'cb_tracker', 'usv_autopilot']


def _launch(work: Path, domain_id: int, per_node: bool, usv: bool) -> tuple[Watcher, ClockListener, Path]:
    shutil.rmtree(work, ignore_errors=True)
    config = mission_file(work / 'mission.yaml', {'duration_s': DURATION_S, 'seed': 21,
                                                  'usv': {'enabled': usv}})
    bag = work / 'bag'
    listener = ClockListener(domain_id)
    extra = ['--processes', 'per-node'] if per_node else []
    return Watcher(start(config, bag, domain_id, *extra)), listener, bag


def _wait_for_sim(watch: Watcher, listener: ClockListener, t_s: float,
                  timeout_s: float = 180.0) -> float | None:
    """Wait until the run reaches ``t_s``; its real-time factor since its first tick (None if
    it did not get there). A fast run can cover the whole wait between two polls, so the
    factor comes from the tick times, not from the polls."""
    if not watch.wait_for(lambda: listener.sim_s >= t_s, timeout_s):
        return None
    return listener.rtf()


def _finish(watch: Watcher, listener: ClockListener, acted_wall: float) -> dict[str, Any]:
    code = watch.wait(timeout_s=120.0)
    stop = time.monotonic() - acted_wall
    listener.close()
    return {'exit_code': code, 'stop_wall_s': round(stop, 2), 'stderr_tail': watch.lines[-8:]}


SHUTDOWN_ERRORS = ('Exception in', 'context is invalid', 'Traceback')


def shutdown_errors(bag: Path) -> list[str]:
    """Lines of the node logs (bag/logs/*.log) that report a failure: a node stopped by the
    supervisor must finish its callback and close, not fail in it."""
    out = []
    for log in sorted((bag / 'logs').glob('*.log')):
        for line in log.read_text(errors='replace').splitlines():
            if any(m in line for m in SHUTDOWN_ERRORS):
                out.append(f'{log.stem}: {line.strip()[:160]}')
    return out


def child_env(pid: int) -> dict[str, str]:
    """The ROS settings in a node process's environment (discovery range, domain, transport)."""
    try:
        raw = (Path('/proc') / str(pid) / 'environ').read_bytes().split(b'\0')
    except OSError:
        return {}
    env = dict(e.decode(errors='replace').partition('=')[::2] for e in raw if b'=' in e)
    return {k: env.get(k, '') for k in ('ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_DOMAIN_ID',
                                        'FASTDDS_BUILTIN_TRANSPORTS', 'ROS_STATIC_PEERS')}


def kill_node(out: Path, domain_id: int, node: str, usv: bool) -> Row:
    work = out / 'node_faults' / f'kill_{node}'
    watch, listener, bag = _launch(work, domain_id, per_node=True, usv=usv)
    fig: dict[str, Any] = {}
    rtf = _wait_for_sim(watch, listener, ACT_AT_S)
    if rtf is None:
        listener.close()
        kill_group(watch.proc)
        watch.wait(30.0)
        return Row(GROUP, f'kill {node}', 'run reaches the kill time', f'did not get going: {watch.text[-300:]}',
                   '-', False)
    pid = node_pid(watch.proc.pid, node)
    fig['child_env'] = child_env(pid)
    sim_at_kill = listener.sim_s
    acted = time.monotonic()
    os.kill(pid, signal.SIGKILL)
    fig.update(_finish(watch, listener, acted))
    fig['sim_at_kill_s'] = sim_at_kill
    fig['rtf'] = round(rtf, 1)
    text = watch.text
    named = f'node {node}' in text and 'exited' in text
    fig.update(completeness(bag) if any(bag.glob('*.mcap')) else {'closed_cleanly': False})
    lost = max(0.0, sim_at_kill - fig.get('end_s', 0.0))
    fig['sim_lost_s'] = round(lost, 1)
    fig['node_log_errors'] = shutdown_errors(bag)
    if node == 'recorder':
        ok = fig['exit_code'] == 1 and named and not fig.get('closed_cleanly') and fig.get('messages', 0) > 0
        expected = ('run stops naming the recorder, exit 1; the bag (not closed) reads back up to '
                    'its last flush')
    else:
        ok = fig['exit_code'] == 1 and named and fig.get('closed_cleanly') and fig.get('complete')
        expected = 'run stops within seconds naming the node, exit 1, bag closed and complete'
    ok = ok and not fig['node_log_errors']
    expected += '; no node fails while stopping'
    observed = (f'exit {fig["exit_code"]} {fig["stop_wall_s"]} s after the kill; node named: {named}; '
                f'bag closed: {fig.get("closed_cleanly")}, complete: {fig.get("complete")}, ends at '
                f'{fig.get("end_s")} s (killed at {sim_at_kill:.1f} s); node log errors: '
                f'{len(fig["node_log_errors"])}')
    return Row(GROUP, f'kill {node}', expected, observed,
               f'{lost:.1f} s sim' if lost > 0.5 else '-', bool(ok), fig)


def signal_run(out: Path, domain_id: int, name: str, sig: int, per_node: bool,
               group: bool = False, usv: bool = False) -> Row:
    work = out / 'node_faults' / name.replace(' ', '_').replace('(', '').replace(')', '')
    watch, listener, bag = _launch(work, domain_id, per_node=per_node, usv=usv)
    rtf = _wait_for_sim(watch, listener, ACT_AT_S)
    if rtf is None:
        listener.close()
        kill_group(watch.proc)
        watch.wait(30.0)
        return Row(GROUP, name, 'run reaches the signal time', f'did not get going: {watch.text[-300:]}',
                   '-', False)
    sim_at = listener.sim_s
    acted = time.monotonic()
    if group:
        kill_group(watch.proc, sig)
    else:
        watch.proc.send_signal(sig)
    fig = _finish(watch, listener, acted)
    fig['sim_at_signal_s'] = sim_at
    fig['rtf'] = round(rtf, 1)
    fig.update(completeness(bag) if any(bag.glob('*.mcap')) else {'closed_cleanly': False})
    lost = max(0.0, sim_at - fig.get('end_s', 0.0))
    fig['sim_lost_s'] = round(lost, 1)
    if sig == signal.SIGKILL:
        lost_wall = lost / max(rtf, 1e-3)
        fig['wall_lost_s'] = round(lost_wall, 2)
        readable = fig.get('messages', 0) > 0
        ok = (not fig.get('closed_cleanly') and readable and not fig.get('gaps')
              and lost_wall <= 2.0 * FLUSH_PERIOD_S + 1.0)
        expected = (f'no clean close; the partial bag reads back without gaps up to the last flush '
                    f'(every {FLUSH_PERIOD_S:g} s of wall time)')
        data_lost = f'{lost:.1f} s sim = {lost_wall:.1f} s wall at {rtf:.1f}x (after the last flush)'
    else:
        code = 130 if sig == signal.SIGINT else 143
        fig['node_log_errors'] = shutdown_errors(bag)
        ok = (fig['exit_code'] == code and fig.get('closed_cleanly') and fig.get('complete')
              and not fig['node_log_errors'])
        expected = f'exit {code}, bag closed and complete up to the signal; no node fails while stopping'
        data_lost = '-' if lost <= 1.0 else f'{lost:.1f} s sim'
    observed = (f'exit {fig["exit_code"]} {fig["stop_wall_s"]} s after the signal; bag closed: '
                f'{fig.get("closed_cleanly")}, complete: {fig.get("complete")}, ends at {fig.get("end_s")} s '
                f'(signal at {sim_at:.1f} s)')
    if 'node_log_errors' in fig:
        observed += f'; node log errors: {len(fig["node_log_errors"])}'
    return Row(GROUP, name, expected, observed, data_lost, bool(ok), fig)


def run(out: Path, domain_id: int, quick: bool = False) -> list[Row]:
    """Quick: one node killed, Ctrl-C per node, SIGTERM and SIGKILL in one process (glider
    only). Full: every node of the default mission (glider + USV) killed in turn, every
    signal in both layouts."""
    rows = []
    if quick:
        rows.append(kill_node(out, domain_id, 'dead_reckoning', usv=False))
        rows.append(signal_run(out, domain_id + 1, 'Ctrl-C (per-node)', signal.SIGINT, True, group=True))
        rows.append(signal_run(out, domain_id + 2, 'SIGTERM (one process)', signal.SIGTERM, False))
        rows.append(signal_run(out, domain_id + 3, 'SIGKILL whole run (one process)', signal.SIGKILL, False,
                               group=True))
        return rows
    for k, node in enumerate(GLIDER_NODES + USV_NODES + ['recorder']):
        rows.append(kill_node(out, domain_id + k % 5, node, usv=True))
    for k, (name, sig, per_node, group) in enumerate((
            ('SIGINT (one process)', signal.SIGINT, False, False),
            ('SIGTERM (one process)', signal.SIGTERM, False, False),
            ('Ctrl-C (per-node)', signal.SIGINT, True, True),
            ('SIGINT (per-node)', signal.SIGINT, True, False),
            ('SIGTERM (per-node)', signal.SIGTERM, True, False),
            ('SIGKILL whole run (one process)', signal.SIGKILL, False, True),
            ('SIGKILL whole run (per-node)', signal.SIGKILL, True, True))):
        rows.append(signal_run(out, domain_id + 5 + k % 5, name, sig, per_node, group=group, usv=True))
    return rows
