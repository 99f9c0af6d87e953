"""Runtime end to end on the test-only node set: recorder, both process layouts, faults.

- the same graph in one process and one process per node records identical trajectories;
- the bag reads back with rosbags and with mcap + mcap_ros2 and holds every message;
- a node that dies or hangs mid-run stops the run with an error naming it, and the bag is
  still closed cleanly.
"""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from bag_read import rosbags_messages as _read_rosbags
from glider_msgs_py.supervisor import _stop_children, run_node_set

TOYS = ['glider_plant=lockstep_toys:Plant', 'imu_sensor=lockstep_toys:Sensor',
        'autopilot=lockstep_toys:Controller', 'recorder']
NAMES = ['glider_plant', 'imu_sensor', 'autopilot', 'recorder']


def _params(tmp: Path, bag: Path, duration_s: float, stall_s: float = 20.0, **sensor) -> Path:
    doc = {
        '/**': {'ros__parameters': {'use_sim_time': True}},
        'clock': {'ros__parameters': {'duration_s': duration_s, 'expected_nodes': NAMES,
                                      'stall_timeout_s': stall_s}},
        'recorder': {'ros__parameters': {'bag_path': str(bag), 'flush_period_s': 0.5}},
        'imu_sensor': {'ros__parameters': {k: float(v) for k, v in sensor.items()} or {'die_at_s': -1.0}},
    }
    path = tmp / 'params.yaml'
    path.write_text(yaml.safe_dump(doc))
    return path


def _plant_x(msgs) -> np.ndarray:
    return np.array([[t, m.pose.pose.position.x] for t, m in msgs])


@pytest.fixture
def toy_env(monkeypatch):
    tests_dir = str(Path(__file__).parent)
    monkeypatch.setenv('PYTHONPATH', tests_dir)
    return tests_dir


@pytest.mark.slow
def test_one_process_and_per_node_record_identical_trajectories(tmp_path, ros_domain, toy_env):
    runs = {}
    for layout in ('one', 'per-node'):
        d = tmp_path / layout
        d.mkdir()
        bag = d / 'bag'
        result = run_node_set(TOYS, _params(d, bag, 20.0), processes=layout, domain_id=ros_domain,
                              log_dir=d / 'logs', progress=False)
        assert result.exit_code == 0, result.error
        assert result.sim_s == pytest.approx(20.0)
        runs[layout] = _read_rosbags(bag)
    a, b = (_plant_x(runs[k]['/glider/truth/odom']) for k in ('one', 'per-node'))
    assert len(a) == 201                     # 10 Hz from t = 0 to 20 s inclusive
    assert np.array_equal(a, b)              # bit for bit
    assert a[-1, 1] == pytest.approx(2.0, abs=1e-3)  # the loop settles at x = 2


@pytest.mark.slow
def test_bag_reads_with_mcap_and_holds_every_message(tmp_path, ros_domain, toy_env):
    bag = tmp_path / 'bag'
    result = run_node_set(TOYS, _params(tmp_path, bag, 10.0), domain_id=ros_domain, progress=False)
    assert result.exit_code == 0, result.error
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['storage_identifier'] == 'mcap'
    counts = {t['topic_metadata']['name']: t['message_count'] for t in meta['topics_with_message_count']}
    # every lockstep message of the run: 10 Hz topics 101, the 2 Hz command 21, /tf from odometry
    assert counts['/glider/truth/odom'] == 101 and counts['/glider/imu'] == 101
    assert counts['/glider/actuators/command'] == 21 and counts['/tf'] == 101
    assert counts['/clock'] == 101
    qos = [t['topic_metadata']['offered_qos_profiles'] for t in meta['topics_with_message_count']]
    assert all(q for q in qos)

    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    mcap_file = next(bag.glob('*.mcap'))
    seen: dict[str, int] = {}
    with open(mcap_file, 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == 'ros2'
        for schema, channel, message, decoded in reader.iter_decoded_messages():
            assert schema.encoding == 'ros2msg' and channel.message_encoding == 'cdr'
            seen[channel.topic] = seen.get(channel.topic, 0) + 1
            if channel.topic == '/tf':
                assert decoded.transforms[0].child_frame_id == 'glider/base_link'
                assert message.log_time == decoded.transforms[0].header.stamp.sec * 10**9 + \
                    decoded.transforms[0].header.stamp.nanosec
    assert seen == {k: v for k, v in counts.items() if v}


@pytest.mark.slow
def test_killed_node_stops_the_run_with_its_name_and_a_readable_bag(tmp_path, ros_domain, toy_env):
    bag = tmp_path / 'bag'
    result = run_node_set(TOYS, _params(tmp_path, bag, 60.0, die_at_s=5.0), processes='per-node',
                          domain_id=ros_domain, log_dir=tmp_path / 'logs', progress=False)
    assert result.exit_code == 1
    assert 'imu_sensor' in result.error and 'exited' in result.error
    msgs = _read_rosbags(bag)                # closed cleanly: metadata.yaml + summary present
    x = _plant_x(msgs['/glider/truth/odom'])
    assert 4.0 <= x[-1, 0] / 1e9 < 60.0


@pytest.mark.slow
def test_hung_node_stalls_the_run_with_node_and_topic_named(tmp_path, ros_domain, toy_env):
    bag = tmp_path / 'bag'
    result = run_node_set(TOYS, _params(tmp_path, bag, 60.0, stall_s=2.0, hang_at_s=3.0),
                          processes='per-node', domain_id=ros_domain, log_dir=tmp_path / 'logs',
                          progress=False)
    assert result.exit_code == 1
    assert 'stalled at t=3.000 s' in result.error
    assert '/glider/imu from node imu_sensor' in result.error
    assert (bag / 'metadata.yaml').is_file()


def test_a_child_that_ignores_sigint_is_escalated_and_named(capsys):
    stubborn = ('import signal, sys, time; signal.signal(signal.SIGINT, signal.SIG_IGN); '
                'signal.signal(signal.SIGTERM, signal.SIG_IGN); print("ready", flush=True); '
                'time.sleep(60)')
    polite = 'import time; print("ready", flush=True); time.sleep(60)'
    children = {name: subprocess.Popen([sys.executable, '-c', code], stdout=subprocess.PIPE,
                                       text=True)
                for name, code in (('stubborn_node', stubborn), ('polite_node', polite))}
    for child in children.values():
        assert child.stdout.readline().strip() == 'ready'   # handlers installed
    _stop_children(children, timeout_s=0.5)
    err = capsys.readouterr().err
    assert children['stubborn_node'].returncode == -9
    assert children['polite_node'].returncode != 0              # KeyboardInterrupt on SIGINT
    assert 'node stubborn_node' in err and 'SIGTERM' in err and 'SIGKILL' in err
    assert 'polite_node' not in err
