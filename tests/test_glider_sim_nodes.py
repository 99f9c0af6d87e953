"""glider_sim nodes in-process: plant + IMU, pressure, GPS and DVL sensors in the lockstep."""
import math
import time

import numpy as np
import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter
from sensor_msgs.msg import NavSatFix, NavSatStatus

from glider_msgs_py import convert, qos, topics
from glider_msgs_py.clock_node import ClockOwner
from glider_msgs_py.geodesy import Datum
from glider_msgs_py.lockstep import LockstepNode
from glider_msgs_py.seawater import depth_from_pressure
from glider_msgs_py.stamps import NS_PER_S
from glider_sim.currents import ConstantCurrent
from glider_sim.dvl_node import DvlNode
from glider_sim.gps_node import GpsNode
from glider_sim.imu_node import ImuNode
from glider_sim.plant import GliderBatch
from glider_sim.plant_node import GliderPlantNode
from glider_sim.pressure_node import PressureNode
from glider_sim.state import eta_from_state

FLOAT = (0.4017, 0.0, -0.3)
DIVE = (0.44, 0.3, 0.3)


def scripted_command(t_s: float) -> list[float]:
    """Float until 12 s, then dive; one NaN message and one out-of-range message."""
    if t_s < 12.0:
        return list(FLOAT)
    if math.isclose(t_s, 15.0):
        return [math.nan, 0.3, 0.3]
    if math.isclose(t_s, 18.0):
        return [0.9, 0.3, 0.3]
    return list(DIVE)


class ScriptedAutopilot(LockstepNode):
    """Test-only stand-in for the autopilot: publishes ``scripted_command`` at 2 Hz."""

    def __init__(self, **kw):
        super().__init__(topics.AUTOPILOT, **kw)
        self.add_output('glider_actuator_command', 2.0)
        self.add_step(2.0, self.step, [], ['glider_actuator_command'])

    def step(self, t, inp):
        return {'glider_actuator_command': convert.joint_state_msg(
            'glider_actuator_command', position=scripted_command(t / NS_PER_S))}


class Listener:
    """Collects every message of the given topics with its stamp (ns)."""

    def __init__(self, ctx, keys):
        self.node = rclpy.create_node('test_listener', context=ctx)
        self.msgs = {k: [] for k in keys}
        for k in keys:
            spec = topics.TOPICS[k]
            self.node.create_subscription(topics.message_class(spec.msg_type), spec.name,
                                          lambda m, k=k: self.msgs[k].append(m), qos.profile(spec.qos))
        self.diags = []
        self.node.create_subscription(DiagnosticArray, topics.TOPICS['diagnostics'].name,
                                      lambda m: self.diags.extend(m.status), qos.profile('events'))

    def stamps(self, key):
        return np.array([m.header.stamp.sec * NS_PER_S + m.header.stamp.nanosec for m in self.msgs[key]])


def run_graph(ctx, nodes, duration_s, listener):
    names = [n.get_name() for n in nodes]
    clock = ClockOwner(parameter_overrides=[Parameter('duration_s', value=duration_s),
                                            Parameter('expected_nodes', value=names)], context=ctx)
    ex = EventsExecutor(context=ctx)
    for n in nodes + [listener.node, clock]:
        ex.add_node(n)
    deadline = time.monotonic() + 120.0
    while not clock.finished and not clock.failure and time.monotonic() < deadline:
        ex.spin_once(timeout_sec=0.1)
    assert clock.finished, clock.failure
    end_ns = int(duration_s * NS_PER_S)
    deadline = time.monotonic() + 15.0     # let the listener receive the last messages
    while time.monotonic() < deadline:
        ex.spin_once(timeout_sec=0.05)
        done = all(len(listener.msgs[k]) and listener.stamps(k)[-1] >= end_ns for k in listener.msgs)
        if done and listener.diags:
            break
    for _ in range(20):
        ex.spin_once(timeout_sec=0.01)


@pytest.mark.slow
def test_plant_and_sensor_nodes_in_the_lockstep(ros_context):
    kw = {'context': ros_context}
    current = [Parameter('current_type', value='constant'), Parameter('current_speed_mps', value=0.2),
               Parameter('current_direction_deg', value=90.0)]
    plant = GliderPlantNode(parameter_overrides=current + [
        Parameter('seed', value=3), Parameter('initial_north_m', value=10.0),
        Parameter('initial_depth_m', value=0.1), Parameter('initial_heading_deg', value=45.0),
        Parameter('initial_r_x_m', value=FLOAT[0]), Parameter('initial_m_b_kg', value=FLOAT[2]),
        Parameter('actuators.m_b_rate_kgps', value=0.05), Parameter('diagnostics_period_s', value=1.0)], **kw)
    assert plant.plant.params.actuators.m_b_rate_kgps == 0.05
    sensors = [ImuNode(parameter_overrides=[Parameter('seed', value=3)], **kw),
               PressureNode(parameter_overrides=[Parameter('seed', value=3)], **kw),
               GpsNode(parameter_overrides=[Parameter('seed', value=3),
                                            Parameter('gps.time_to_fix_s', value=5.0),
                                            Parameter('datum_lat_deg', value=63.4),
                                            Parameter('datum_lon_deg', value=10.4)], **kw),
               DvlNode(parameter_overrides=[Parameter('seed', value=3)], **kw)]
    keys = ['glider_truth_odom', 'glider_truth_accel', 'glider_truth_current', 'glider_actuator_state',
            'glider_imu', 'glider_pressure', 'glider_gps', 'glider_dvl']
    listener = Listener(ros_context, keys)
    duration = 30.0
    run_graph(ros_context, [plant, ScriptedAutopilot(**kw)] + sensors, duration, listener)
    m = listener.msgs

    # every lockstep output once per period, at its registry rate
    for key, rate in (('glider_truth_odom', 10), ('glider_truth_accel', 10), ('glider_actuator_state', 10),
                      ('glider_truth_current', 1), ('glider_imu', 10), ('glider_pressure', 2),
                      ('glider_gps', 1), ('glider_dvl', 5)):
        st = listener.stamps(key)
        assert np.array_equal(st, np.arange(len(st)) * NS_PER_S // rate), key
        assert len(st) == int(duration * rate) + 1, key

    # the node reproduces the core run with the delayed command (latest stamped before t)
    ref = GliderBatch(1, plant.plant.params, 0.1, ConstantCurrent(0.2, 90.0),
                      eta0=[10.0, 0.0, 0.1, 0.0, 0.0, math.radians(45.0)], actuators0=[FLOAT[0], 0.0, FLOAT[2]])
    truth = [ref.x[0]]
    for k in range(1, int(duration * 10) + 1):
        stamp = ((k - 1) // 5) * 0.5
        ref.step(scripted_command(stamp) if (k - 1) % 5 == 0 else None)
        truth.append(ref.x[0])
    truth = np.array(truth)
    odom = [convert.odometry_to_ned(msg) for msg in m['glider_truth_odom']]
    pos = np.array([o[0] for o in odom])
    euler = np.array([o[1] for o in odom])
    assert np.allclose(pos, truth[:, 0:3], atol=1e-9)
    assert np.allclose(euler, eta_from_state(truth)[:, 3:6], atol=1e-9)
    act = np.array([convert.joint_state_values(msg, 'glider_actuator_state') for msg in m['glider_actuator_state']])
    assert np.allclose(act, truth[:, 13:16], atol=1e-12)
    assert pos[-1, 2] > 2.0 and pos[100, 2] < 0.2                     # floated, then dived
    assert np.allclose(act[-1], DIVE, atol=1e-9)
    assert act[:, 0].max() <= plant.plant.params.actuators.r_x_max_m
    cur = np.array([convert.vector3_to_ned(msg) for msg in m['glider_truth_current']])
    assert np.allclose(cur, [0.0, 0.2, 0.0], atol=1e-12)
    assert m['glider_truth_current'][0].vector.x == pytest.approx(0.2)   # ENU: east = x

    # IMU: at the surface the accelerometer reads gravity up (FLU +z), attitude near truth
    imu = [convert.imu_to_ned(msg) for msg in m['glider_imu']]
    att_err = np.array([i[0] for i in imu]) - euler
    att_err[:, 2] = (att_err[:, 2] + math.pi) % (2 * math.pi) - math.pi
    assert np.all(np.abs(att_err[:, :2]) < math.radians(1.5)) and np.all(np.abs(att_err[:, 2]) < math.radians(4))
    assert m['glider_imu'][50].linear_acceleration.z == pytest.approx(9.81 * math.cos(euler[50, 1]) * math.cos(euler[50, 0]), abs=0.05)
    assert m['glider_imu'][0].orientation_covariance[0] > 0.0

    # pressure: absolute, depth within the transducer error
    depth = np.array([depth_from_pressure(msg.fluid_pressure) for msg in m['glider_pressure']])
    assert np.all(np.abs(depth - np.maximum(truth[::5, 2], 0.0)) < 0.15)

    # GPS: a fix after 5 s at the surface, around the datum in WGS84; none once submerged
    datum = Datum(63.4, 10.4)
    status = np.array([msg.status.status for msg in m['glider_gps']])
    assert np.all(status[:4] == NavSatStatus.STATUS_NO_FIX) and np.all(status[4:12] == NavSatStatus.STATUS_FIX)
    fixes = [convert.navsatfix_to_ned(msg, datum) for msg in m['glider_gps'][4:12]]
    assert all(np.linalg.norm(f[:2] - truth[10 * (4 + i), 0:2]) < 15.0 for i, f in enumerate(fixes))
    assert status[-1] == NavSatStatus.STATUS_NO_FIX
    for msg in m['glider_gps'][:4] + m['glider_gps'][-1:]:   # no fake position at (0, 0)
        assert all(math.isnan(v) for v in (msg.latitude, msg.longitude, msg.altitude))
        assert msg.position_covariance_type == NavSatFix.COVARIANCE_TYPE_UNKNOWN

    # DVL: no ping at the surface, water-relative velocity below
    dvl = m['glider_dvl']
    assert dvl[10].twist.covariance[0] == -1.0
    v, c = convert.twist_cov_to_frd(dvl[-1])
    assert c[0, 0] > 0.0 and np.allclose(v, truth[-1, 7:10], atol=6 * np.sqrt(np.diag(c)).max())

    # the NaN and the out-of-range command: counted once each, reported, the run went on
    plant_diags = [s for s in listener.diags if s.name == topics.GLIDER_PLANT]
    last = {kv.key: kv.value for kv in plant_diags[-1].values}
    assert last['count.rejected.glider_actuator_command'] == '2'


def test_node_parameter_errors_name_the_parameter(ros_context):
    kw = {'context': ros_context}
    with pytest.raises(ValueError, match='current_amplitude_mps'):
        GliderPlantNode(parameter_overrides=[Parameter('current_type', value='constant'),
                                             Parameter('current_amplitude_mps', value=0.1)], **kw)
    with pytest.raises(ValueError, match='current_whirl'):
        GliderPlantNode(node_name='p2', parameter_overrides=[Parameter('current_whirl', value=1.0)], **kw)
    with pytest.raises(ValueError, match='substeps'):
        GliderPlantNode(node_name='p3', parameter_overrides=[Parameter('odom_rate_hz', value=2.0)], **kw)
    with pytest.raises(ValueError, match='imu.bias_tau'):
        ImuNode(parameter_overrides=[Parameter('imu.bias_tau', value=3.0)], **kw)
    with pytest.raises(ValueError, match='datum_lat_deg'):
        GpsNode(parameter_overrides=[Parameter('datum_lat_deg', value=123.0)], **kw)
    with pytest.raises(ValueError, match="'seed'"):
        PressureNode(parameter_overrides=[Parameter('seed', value='one')], **kw)
    tidal = GliderPlantNode(node_name='p4', parameter_overrides=[
        Parameter('current_type', value='profile'), Parameter('current_depths_m', value=[0.0, 50.0]),
        Parameter('current_speeds_mps', value=[0.3, 0.1]), Parameter('current_direction_deg', value=180.0),
        Parameter('substeps', value=2)], **kw)
    assert tidal.plant.dt == pytest.approx(0.05)
    assert np.allclose(tidal.plant.current.velocity_ned(0.0, np.array([[0, 0, 25.0]])), [[-0.2, 0, 0]])
