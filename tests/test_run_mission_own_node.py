"""scripts/run_mission.py --node NAME=module:Class: a node of the mission runs as the user's
class (same name, parameters and topics), here the zero-cost replay class of the graph-floor
benchmark in place of the glider plant; and its error cases."""
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from bag_read import rosbags_messages
from glider_msgs_py import topics
from glider_msgs_py.node_set import replace_nodes

REPO = Path(__file__).resolve().parents[1]


def test_replace_nodes_puts_the_spec_in_place_and_names_bad_ones():
    names = ['glider_plant', 'guidance', 'recorder']
    spec = 'guidance=glider_gnc.guidance_node:GuidanceNode'
    assert replace_nodes(names, [spec]) == ['glider_plant', spec, 'recorder']
    with pytest.raises(ValueError, match="'usv_plant' is not a node of this mission"):
        replace_nodes(names, ['usv_plant=usv_tracker.otter_node:OtterPlantNode'])
    with pytest.raises(ValueError, match='cannot import glider_gnc.guidance_node:Nope'):
        replace_nodes(names, ['guidance=glider_gnc.guidance_node:Nope'])
    with pytest.raises(ValueError, match='expected NAME=module:Class'):
        replace_nodes(names, ['guidance=glider_gnc.guidance_node'])


@pytest.mark.slow
def test_a_replaced_plant_runs_in_the_graph_and_its_messages_are_recorded(tmp_path, ros_domain):
    bag = tmp_path / 'bag'
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(REPO / 'benchmarks'), os.environ.get('PYTHONPATH', '')]))
    proc = subprocess.run(
        [sys.executable, str(REPO / 'scripts' / 'run_mission.py'), '--duration', '30', '--quiet',
         '--record', str(bag), '--domain-id', str(ros_domain),
         '--node', 'glider_plant=zero_cost_nodes:Zero_glider_plant'],
        capture_output=True, text=True, timeout=300, env=env)
    assert proc.returncode == 0, proc.stderr[-3000:]
    msgs = rosbags_messages(bag)
    odom = msgs[topics.TOPICS['glider_truth_odom'].name]
    assert len(odom) == 301                       # 10 Hz from 0 to 30 s, stamped on schedule
    stamps = np.array([m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _, m in odom])
    assert np.all(np.diff(stamps) == 10**8)
    # the replayed plant never moves (the real one drifts in the current from the first tick)
    pos = np.array([[m.pose.pose.position.x, m.pose.pose.position.y] for _, m in odom])
    assert np.ptp(pos, axis=0).max() == 0.0
    assert len(msgs[topics.TOPICS['glider_imu'].name]) == 301   # the real sensors read it on schedule
