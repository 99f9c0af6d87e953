"""Runs of the default mission through the node graph (scripts/run_mission.py), measured.

Each run is a fresh ``scripts/run_mission.py`` process on its own ROS domain with recording
on. Measured: wall time and real-time factor as the run script reports them (start-up
included), the real-time factor of the ticking alone (from the clock's 'lockstep start' log
line to the last progress line), the CPU time of the run and all its processes, and (on
request) the resident memory of every process of the run sampled every few seconds.
"""
from __future__ import annotations

import json
import os
import re
import resource
import subprocess
import sys
import threading
import time
from pathlib import Path

import yaml

REPO = Path(__file__).resolve().parents[1]
_START = re.compile(r'\[INFO\] \[(\d+\.\d+)\] \[clock\]: lockstep start')
_PROGRESS = re.compile(r'sim (\d+):(\d\d):(\d\d) / ')


def navigation_method() -> str:
    """'rnn' when the LSTM model ships with glider_gnc, else 'slocum' (issue 9)."""
    try:
        from glider_gnc.navigation import default_model_path
        return 'rnn' if Path(default_model_path()).is_file() else 'slocum'
    except Exception:  # the package moved or failed to import: the Slocum baseline still runs
        return 'slocum'


def mission_config(work: Path, duration_s: float, method: str | None = None) -> Path:
    """The default mission (config/default_mission.yaml) with this duration and DR method."""
    cfg = yaml.safe_load((REPO / 'config' / 'default_mission.yaml').read_text())
    cfg['duration_s'] = float(duration_s)
    cfg['glider']['navigation']['method'] = method or navigation_method()
    path = work / f'mission_{int(duration_s)}s.yaml'
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    return path


def ros_env() -> dict:
    """Environment of every graph run: discovery on this machine only, UDP transport."""
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               FASTDDS_BUILTIN_TRANSPORTS='UDPv4', PYTHONUNBUFFERED='1')
    env.pop('ROS_STATIC_PEERS', None)
    return env


def unique_domain(k: int) -> int:
    """A ROS domain id for run k of this benchmark process (1..230, away from the tests')."""
    return 1 + (os.getpid() * 13 + 37 * k) % 230


def process_tree(pid: int) -> list[int]:
    """pid and all its descendants."""
    out = [pid]
    try:
        kids = subprocess.run(['ps', '--ppid', str(pid), '-o', 'pid='], capture_output=True,
                              text=True, timeout=10).stdout.split()
    except (OSError, subprocess.TimeoutExpired):
        return out
    for c in kids:
        out += process_tree(int(c))
    return out


def rss_by_process(pid: int) -> dict[str, float]:
    """Resident memory (MB) of the run's processes, by node name ('supervisor' for the run)."""
    out: dict[str, float] = {}
    for p in process_tree(pid):
        try:
            argv = Path(f'/proc/{p}/cmdline').read_bytes().split(b'\0')
            status = Path(f'/proc/{p}/status').read_text()
        except OSError:
            continue
        names = [a.decode() for a in argv]
        label = names[names.index('glider_msgs_py.launch_node') + 1] if 'glider_msgs_py.launch_node' in names else (
            'supervisor' if p == pid else f'pid {p}')
        m = re.search(r'VmRSS:\s+(\d+) kB', status)
        if m:
            out[label] = int(m.group(1)) / 1024
    return out


_FINISHED = re.compile(r'run finished: ([\d.]+) s sim in ([\d.]+) s wall \(([\d.]+)x real time\)')


def _summary_from_log(text: str) -> dict:
    """sim_s, wall_s, rtf from the run script's last line (a run without a bag)."""
    m = _FINISHED.search(text)
    if m is None:
        raise RuntimeError(f'no "run finished" line in the run\'s output: {text[-800:]}')
    return {'sim_s': float(m.group(1)), 'wall_s': float(m.group(2)), 'rtf': float(m.group(3))}


def run_mission(config: Path, layout: str, domain_id: int, work: Path, tag: str,
                sample_rss_s: float = 0.0, extra_args: tuple[str, ...] = (),
                record: bool = True, pythonpath: str = '') -> dict:
    """One run; returns its figures (and the RSS samples [(t_s, {process: MB})] if asked).
    extra_args go to the run script; pythonpath is put before the inherited PYTHONPATH."""
    bag = work / f'bag-{tag}'
    cmd = [sys.executable, str(REPO / 'scripts' / 'run_mission.py'), '--config', str(config),
           '--processes', layout, '--domain-id', str(domain_id),
           *(['--record', str(bag)] if record else ['--no-record']), *extra_args]
    env = ros_env()
    if pythonpath:
        env['PYTHONPATH'] = os.pathsep.join(p for p in (pythonpath, env.get('PYTHONPATH', '')) if p)
    lines: list[tuple[float, str]] = []
    samples: list[tuple[float, dict[str, float]]] = []
    ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    launched = time.time()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True, cwd=REPO)

    def read() -> None:
        for line in proc.stderr:
            lines.append((time.time(), line))

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    while proc.poll() is None:
        if sample_rss_s > 0:
            samples.append((time.time() - launched, rss_by_process(proc.pid)))
        time.sleep(sample_rss_s if sample_rss_s > 0 else 0.5)
    reader.join(timeout=10)
    ended = time.time()
    ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)
    text = ''.join(line for _, line in lines)
    summary_path = bag / 'summary.json'
    if proc.returncode != 0 or (record and not summary_path.is_file()):
        raise RuntimeError(f'{layout} run failed (exit {proc.returncode}): {text[-1500:]}')
    summary = json.loads(summary_path.read_text()) if record else _summary_from_log(text)
    start = next((float(m.group(1)) for _, line in lines if (m := _START.search(line))), None)
    progress = [t for t, line in lines if _PROGRESS.search(line)]
    ticking_end = progress[-1] if progress else ended
    result = {'layout': layout, 'sim_s': summary['sim_s'], 'wall_s': summary['wall_s'],
              'rtf': summary['rtf'], 'cpu_s': round(cpu, 2), 'messages': sum(summary.get('messages', {}).values()),
              'process_wall_s': round(ended - launched, 2)}
    if start is not None and ticking_end > start:
        result['startup_s'] = round(start - launched, 2)
        result['ticking_rtf'] = round(summary['sim_s'] / (ticking_end - start), 2)
    if samples:
        result['rss_samples'] = [(round(t, 1), s) for t, s in samples]
        result['ticking_window_s'] = (round((start or launched) - launched, 1), round(ticking_end - launched, 1))
    return result
