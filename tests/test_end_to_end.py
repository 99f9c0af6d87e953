"""End to end: the real run script starts the real node set, records a bag, and the bag holds
a plausible, complete, reproducible mission.

A short version of the default mission (glider + USV) is run through scripts/run_mission.py
exactly as a user would, in one process and in one process per node.
"""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

import conftest
from bag_read import rosbags_messages as _messages, rosbags_raw as _raw
from glider_msgs_py import topics

REPO = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow


def _mission(tmp: Path, duration_s: float, **glider) -> Path:
    raw = yaml.safe_load((REPO / 'config' / 'default_mission.yaml').read_text())
    raw['duration_s'] = duration_s
    raw['glider']['navigation'].update(glider)
    path = tmp / 'mission.yaml'
    path.write_text(yaml.safe_dump(raw))
    return path


def _run(config: Path, bag: Path, domain: int, *extra: str) -> subprocess.CompletedProcess:
    cmd = [sys.executable, str(REPO / 'scripts' / 'run_mission.py'), '--config', str(config),
           '--record', str(bag), '--domain-id', str(domain), '--quiet', *extra]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=900)


def _positions(msgs) -> np.ndarray:
    return np.array([[t / 1e9, m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z]
                     for t, m in msgs])


@pytest.fixture(scope='module')
def default_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp('e2e')
    bag = tmp / 'bag'
    proc = _run(_mission(tmp, 600.0), bag, next(conftest._domains))
    assert proc.returncode == 0, proc.stderr[-3000:]
    return bag, proc, _messages(bag)


def test_run_script_records_every_lockstep_message(default_run):
    bag, proc, msgs = default_run
    assert 'run finished: 600.0 s sim' in proc.stderr
    for key in ('glider_truth_odom', 'glider_imu', 'glider_pressure', 'glider_gps', 'glider_nav_odom',
                'glider_reference', 'glider_actuator_command', 'usv_truth_odom', 'usv_acoustic_fix',
                'usv_thruster_command'):
        spec = topics.TOPICS[key]
        expected = int(round(600.0 * spec.rate_hz)) + 1
        assert len(msgs[spec.name]) == expected, (spec.name, len(msgs[spec.name]), expected)
    assert len(msgs['/tf']) == len(msgs['/glider/truth/odom']) + len(msgs['/usv/truth/odom'])
    for name in ('mission.yaml', 'params.yaml', 'summary.json', 'metadata.yaml'):
        assert (bag / name).is_file()


def test_glider_flies_the_depth_band_and_the_usv_stays_close(default_run):
    _, _, msgs = default_run
    g = _positions(msgs['/glider/truth/odom'])
    u = _positions(msgs['/usv/truth/odom'])
    depth = -g[:, 3]
    # the default plan: a 300 s first dive (deep into the 5-60 m band), then up for a GPS fix
    assert depth.max() > 30.0
    deepest = g[np.argmax(depth), 0]
    assert 200.0 < deepest < 420.0
    assert np.any(depth[g[:, 0] > deepest] < 0.5)    # back at the surface
    fixes = [m for _, m in msgs['/glider/gps/fix'] if m.status.status >= 0]
    assert len(fixes) > 0
    north_progress = g[-1, 2] - g[0, 2]             # ENU y is north: the first leg heads north
    assert north_progress > 100.0
    rng = np.hypot(g[:, 1] - u[:, 1], g[:, 2] - u[:, 2])
    assert np.percentile(rng[len(rng) // 2:], 95) < 50.0


def test_same_seed_reproduces_the_run_bit_for_bit(default_run, tmp_path):
    bag, _, _ = default_run
    proc = _run(bag / 'mission.yaml', tmp_path / 'again', next(conftest._domains))
    assert proc.returncode == 0, proc.stderr[-3000:]
    first, again = _raw(bag), _raw(tmp_path / 'again')
    for name in ('/glider/truth/odom', '/glider/nav/odom', '/usv/truth/odom', '/glider/actuators/command',
                 '/glider/imu', '/usv/acoustic/fix', '/glider/guidance/reference',
                 '/glider/autopilot/status', '/tf'):
        assert first[name] == again[name], name   # same stamps, same bytes, same order


def test_one_process_per_node_gives_the_same_trajectories(tmp_path):
    config = _mission(tmp_path, 120.0)
    one = _run(config, tmp_path / 'one', next(conftest._domains))
    per = _run(config, tmp_path / 'per', next(conftest._domains), '--processes', 'per-node')
    assert one.returncode == 0, one.stderr[-3000:]
    assert per.returncode == 0, per.stderr[-3000:]
    a, b = _messages(tmp_path / 'one'), _messages(tmp_path / 'per')
    for name in ('/glider/truth/odom', '/usv/truth/odom'):
        pa, pb = _positions(a[name]), _positions(b[name])
        assert pa.shape == pb.shape
        assert np.allclose(pa, pb, rtol=0, atol=1e-9), name
    assert (tmp_path / 'per' / 'logs' / 'glider_plant.log').is_file()
