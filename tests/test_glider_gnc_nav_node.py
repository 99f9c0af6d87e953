"""DeadReckoningNode in-process: a replay node publishes the sensor messages of a dive."""
import math

import numpy as np
import pytest
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from glider_gnc.dead_reckoning_node import DeadReckoningNode
from glider_gnc.navigation import (DeadReckoning, DeadReckoningParams, LstmNetwork,
                                   VelocityObserverModel, body_velocity_from_ned, load_model,
                                   relative_velocity_ned, save_model)
from glider_gnc.navigation.features import THESIS_INPUTS, input_columns
from glider_msgs_py import convert, topics
from glider_msgs_py.clock_node import ClockOwner
from glider_msgs_py.geodesy import Datum
from glider_msgs_py.lockstep import LockstepNode
from glider_msgs_py.seawater import pressure_from_depth
from glider_msgs_py.stamps import NS_PER_S
from lockstep_toys import spin_until_finished

DATUM = Datum(59.9, 10.7)
CURRENT = np.array([0.0, 0.1])  # m/s NED
DT = 0.1


def dive_scenario(duration_s=220.0):
    """Surface (fixes from 0 s), dive 20-100 s, climb 100-180 s, surface (fixes from 190 s)."""
    n = int(round(duration_s / DT)) + 1
    t = np.arange(n) * DT
    depth = np.clip(np.where(t < 100.0, 0.15 * (t - 20.0), 0.15 * (180.0 - t)), 0.0, None)
    theta = np.where((t >= 20.0) & (t < 100.0), -math.radians(25.0),
                     np.where((t >= 100.0) & (t < 180.0), math.radians(25.0), 0.0))
    psi = np.full(n, math.radians(45.0))
    euler = np.column_stack([np.zeros(n), theta, psi])
    speed = np.where(depth > 0.0, 0.15 / math.tan(math.radians(25.0)), 0.0)
    u = speed / math.cos(math.radians(25.0))
    body = np.column_stack([u, np.zeros(n), np.zeros(n)])
    v_rel = relative_velocity_ned(*body.T, *euler.T)
    pos = np.zeros((n, 2))
    for k in range(1, n):
        pos[k] = pos[k - 1] + (v_rel[k, :2] + CURRENT) * DT
    fix = (t < 20.0) | (t >= 190.0)
    return {'t': t, 'depth': depth, 'euler': euler, 'body': body, 'pos': pos, 'fix': fix,
            'actuators': np.column_stack([np.full(n, 0.42), np.zeros(n), np.where(t < 100, 0.3, -0.3)])}


class Replay(LockstepNode):
    """Publishes the scenario's sensor and truth messages on the registry's schedule."""

    def __init__(self, sc, **kw):
        super().__init__('sensor_replay', **kw)
        self.sc = sc
        rates = {'glider_imu': 10.0, 'glider_actuator_state': 10.0, 'glider_pressure': 2.0,
                 'glider_gps': 1.0, 'glider_truth_odom': 10.0, 'glider_truth_current': 1.0}
        for key, rate in rates.items():
            self.add_output(key, rate)
        self.add_step(10.0, self.step, [], list(rates))

    def step(self, t_ns, _):
        k = int(round(t_ns / NS_PER_S / DT))
        sc, out = self.sc, {}
        euler = sc['euler'][k]
        out['glider_imu'] = convert.imu_msg(euler, [0.0, 0.0, 0.0], [0.0, 0.0, -9.81])
        out['glider_actuator_state'] = convert.joint_state_msg('glider_actuators',
                                                               position=sc['actuators'][k])
        if self.due('glider_pressure', t_ns):
            out['glider_pressure'] = convert.fluid_pressure_msg(pressure_from_depth(sc['depth'][k]))
        if self.due('glider_gps', t_ns):
            p = [sc['pos'][k][0], sc['pos'][k][1], 0.0] if sc['fix'][k] else None
            out['glider_gps'] = convert.navsatfix_msg(p, DATUM, 2.0, 3.0)
        if self.due('glider_truth_odom', t_ns):
            c_body = body_velocity_from_ned(np.array([[CURRENT[0], CURRENT[1], 0.0]]), *euler[:, None])[0]
            v_ground = sc['body'][k] + c_body
            out['glider_truth_odom'] = convert.odometry_msg(
                [sc['pos'][k][0], sc['pos'][k][1], sc['depth'][k]], euler, v_ground, [0.0, 0.0, 0.0])
        if self.due('glider_truth_current', t_ns):
            out['glider_truth_current'] = convert.vector3_msg_ned([CURRENT[0], CURRENT[1], 0.0])
        return out


def run_node(ctx, sc, params, replay_cls=None):
    kw = {'context': ctx}
    ex = EventsExecutor(context=ctx)
    duration = float(sc['t'][-1])
    clock = ClockOwner(parameter_overrides=[Parameter('duration_s', value=duration),
                                            Parameter('expected_nodes', value=['sensor_replay', 'dead_reckoning'])], **kw)
    replay = (replay_cls or Replay)(sc, **kw)
    dr = DeadReckoningNode(parameter_overrides=[Parameter(k, value=v) for k, v in params.items()], **kw)
    odom, diags = [], []
    listener = Node('nav_probe', **kw)
    listener.create_subscription(Odometry, topics.TOPICS['glider_nav_odom'].name,
                                 lambda m: odom.append(m), 100)
    listener.create_subscription(DiagnosticArray, topics.TOPICS['diagnostics'].name,
                                 lambda m: diags.append(m), 100)
    for n in (clock, replay, dr, listener):
        ex.add_node(n)
    spin_until_finished(ex, clock, limit_s=120.0, timeout_s=0.05, drain=20)
    for n in (clock, replay, dr, listener):
        n.destroy_node()
    return dr, odom, diags


def core_reference(sc, method, model=None, true_rel=False):
    """The batch core on the scenario's numbers (what the node must reproduce)."""
    params = DeadReckoningParams(method=method, velocity_error_std_mps=0.03)
    core = DeadReckoning(1, params, model, np.zeros((1, 2)), np.zeros((1, 2)))
    track = {}
    for k, t in enumerate(sc['t']):
        d = sc['depth'][(k // 5) * 5]  # pressure at 2 Hz, held
        gps = sc['pos'][k][None] if (sc['fix'][k] and k % 10 == 0) else None
        core.step(t, sc['euler'][k][None], np.zeros((1, 3)), np.array([[0.0, 0.0, -9.81]]),
                  np.array([d]), sc['actuators'][k][None], gps,
                  sc['body'][k][None] if true_rel else None)
        if k % 5 == 0:
            track[int(round(t * 10)) * 100_000_000] = core.position_ne[0].copy()
    return track


def _positions(odom):
    return {m.header.stamp.sec * NS_PER_S + m.header.stamp.nanosec:
            convert.ned_vec(m.pose.pose.position)[:2] for m in odom}


def tiny_model():
    rng = np.random.default_rng(5)
    nets = []
    for name in ('surge', 'sway'):
        cols = input_columns(THESIS_INPUTS[name])
        h = 6
        layer = (rng.normal(0, 0.3, (4 * h, len(cols))), rng.normal(0, 0.3, (4 * h, h)), rng.normal(0, 0.1, 4 * h))
        nets.append(LstmNetwork(THESIS_INPUTS[name], [layer], rng.normal(0, 0.3, (1, h)), np.zeros(1),
                                np.zeros(len(cols)), np.ones(len(cols)), 0.3 if name == 'surge' else 0.0, 0.05))
    return VelocityObserverModel(nets[0], nets[1], 0.5, {})


def test_slocum_node_reproduces_the_core_and_reports_the_surfacing(ros_context):
    sc = dive_scenario()
    params = {'method': 'slocum', 'datum_lat_deg': 59.9, 'datum_lon_deg': 10.7,
              'velocity_error_std_mps': 0.03}
    dr, odom, diags = run_node(ros_context, sc, params)
    got = _positions(odom)
    ref = core_reference(sc, 'slocum')
    assert len(got) == len(sc['t'][::5])  # one nav message every 0.5 s, none missing
    for stamp, p in got.items():  # fixes pass through lat/lon: sub-millimetre round trip
        assert np.allclose(p, ref[stamp], atol=2e-3), stamp
    # submerged the covariance grows; after the surfacing fix it is small again
    cov = {m.header.stamp.sec: m.pose.covariance[0] for m in odom}
    assert cov[150] > cov[30] > cov[10] and cov[200] < cov[150]
    events = [kv for a in diags for s in a.status for kv in s.values if kv.key == 'dr_error_m']
    assert len(events) == 1
    # the undetected current (0.1 m/s) over 170 s without a fix dominates the error
    assert float(events[0].value) == pytest.approx(0.1 * 170.0, rel=0.25)
    assert dr.core.current.dives[0] == 1 and dr.core.current_ne[0, 1] > 0.05


def test_oracle_node_uses_the_true_relative_velocity(ros_context):
    sc = dive_scenario(60.0)
    _, odom, _ = run_node(ros_context, sc, {'method': 'oracle', 'velocity_error_std_mps': 0.03})
    ref = core_reference(sc, 'oracle', true_rel=True)
    got = _positions(odom)
    assert max(np.abs(got[s] - ref[s]).max() for s in got) < 2e-3


def recorded_flight(duration_s=320.0):
    """Sensor samples of a real flight (glider_sim plant and sensors, the autopilot): a 12 m
    dive and climb, a surfacing with fixes, in a 0.2 m/s current; same layout as dive_scenario."""
    from glider_gnc.training.missions import MissionPlan
    from glider_gnc.training.simulate import MissionBatch
    plan = MissionPlan('rec', 'straight', duration_s=duration_s, heading_deg=40.0, depth_max_m=12.0,
                       cycles_per_surfacing=1, surface_hold_s=10.0,
                       current={'type': 'constant', 'speed_mps': 0.2, 'direction_deg': 120.0})
    log = {k: [] for k in ('euler', 'omega', 'force', 'depth', 'actuators', 'gps', 'body', 'pos', 'current')}
    def rec(tick):
        for key, value in (('euler', tick.euler[0]), ('omega', tick.omega[0]), ('force', tick.force[0]),
                           ('depth', tick.depth[0]), ('actuators', tick.actuators[0]),
                           ('gps', tick.gps_ne[0]), ('body', tick.nu_r[0]), ('pos', tick.truth_ne[0]),
                           ('current', tick.current_ne[0])):
            log[key].append(np.array(value, dtype=float))
    MissionBatch([plan], seed=7).run([rec])
    sc = {k: np.array(v) for k, v in log.items()}
    sc['t'] = np.arange(len(sc['depth'])) * DT
    return sc


class RecordedReplay(Replay):
    """Publishes the recorded samples as the sensor nodes would (IMU, actuators 10 Hz, pressure
    2 Hz, GPS 1 Hz) plus the truth the oracle reads."""

    def step(self, t_ns, _):
        k = int(round(t_ns / NS_PER_S / DT))
        sc, out = self.sc, {}
        out['glider_imu'] = convert.imu_msg(sc['euler'][k], sc['omega'][k], sc['force'][k])
        out['glider_actuator_state'] = convert.joint_state_msg('glider_actuators', position=sc['actuators'][k])
        if self.due('glider_pressure', t_ns):
            out['glider_pressure'] = convert.fluid_pressure_msg(pressure_from_depth(sc['depth'][k]))
        if self.due('glider_gps', t_ns):
            fix = sc['gps'][k]
            out['glider_gps'] = convert.navsatfix_msg(
                [fix[0], fix[1], 0.0] if np.all(np.isfinite(fix)) else None, DATUM, 2.5, 5.0)
        if self.due('glider_truth_odom', t_ns):
            cur = np.array([[sc['current'][k][0], sc['current'][k][1], 0.0]])
            v_ground = sc['body'][k] + body_velocity_from_ned(cur, *sc['euler'][k][:, None])[0]
            out['glider_truth_odom'] = convert.odometry_msg(
                [sc['pos'][k][0], sc['pos'][k][1], sc['depth'][k]], sc['euler'][k], v_ground, sc['omega'][k])
        if self.due('glider_truth_current', t_ns):
            out['glider_truth_current'] = convert.vector3_msg_ned([sc['current'][k][0], sc['current'][k][1], 0.0])
        return out


def test_rnn_node_on_a_recorded_flight_matches_the_batch_core(ros_context, tmp_path):
    sc = recorded_flight()
    path = save_model(tiny_model(), tmp_path / 'tiny.npz')
    model = load_model(path)
    core = DeadReckoning(1, DeadReckoningParams(method='rnn', velocity_error_std_mps=0.03), model,
                         np.zeros((1, 2)), np.zeros((1, 2)))
    ref, events = {}, 0
    for k, t in enumerate(sc['t']):
        gps = sc['gps'][k][None] if np.all(np.isfinite(sc['gps'][k])) else None
        core.step(t, sc['euler'][k][None], sc['omega'][k][None], sc['force'][k][None],
                  np.array([sc['depth'][k]]), sc['actuators'][k][None], gps)
        events += int(core.events.mask[0])
        if k % 5 == 0:
            ref[k * 100_000_000] = core.position_ne[0].copy()
    assert events == 1  # one dive, one surfacing
    dr, odom, _ = run_node(ros_context, sc, {'method': 'rnn', 'model_path': str(path),
                                             'velocity_error_std_mps': 0.03}, RecordedReplay)
    got = _positions(odom)
    assert len(got) == len(ref)
    assert max(np.abs(got[s] - ref[s]).max() for s in got) < 2e-3
    assert dr.surfacings == 1 and math.isfinite(dr.last_error_m)


def test_bad_parameters_fail_with_their_names(ros_context):
    with pytest.raises(ValueError, match='parameter method'):
        DeadReckoningNode(context=ros_context, parameter_overrides=[Parameter('method', value='ekf')])
    with pytest.raises(ValueError, match='parameter model_path: .*missing.npz'):
        DeadReckoningNode(context=ros_context, parameter_overrides=[
            Parameter('method', value='rnn'), Parameter('model_path', value='/tmp/missing.npz')])


def test_node_defaults_are_the_cores_default_params(ros_context, tmp_path):
    """The batch mission simulator navigates with default_params: the node must too."""
    from glider_gnc.navigation.dead_reckoning import default_params
    model_file = save_model(tiny_model(), tmp_path / 'tiny.npz')
    for method, extra in (('slocum', []), ('oracle', []),
                          ('rnn', [Parameter('model_path', value=str(model_file))])):
        node = DeadReckoningNode(context=ros_context,
                                 parameter_overrides=[Parameter('method', value=method)] + extra)
        try:
            assert node.params == default_params(method, node.model, 0.1), method
        finally:
            node.destroy_node()
    node = DeadReckoningNode(context=ros_context, parameter_overrides=[
        Parameter('method', value='slocum'), Parameter('depth_std_m', value=0.02)])
    assert node.params.depth_rate.depth_std == 0.02 != default_params('slocum').depth_rate.depth_std
    node.destroy_node()


def test_current_model_parameter_selects_the_estimator_auto_by_default(ros_context):
    from glider_gnc.navigation.current_estimation import CurrentEstimator
    from glider_gnc.navigation.current_trend import CurrentTrendEstimator
    node = DeadReckoningNode(context=ros_context, parameter_overrides=[
        Parameter('method', value='slocum'), Parameter('current_model', value='trend'),
        Parameter('current_trend_random_walk_mps_per_h_per_sqrt_h', value=0.1)])
    try:
        assert isinstance(node.core.current, CurrentTrendEstimator)
        assert node.params.current.trend_random_walk_mps_per_h_per_sqrt_h == 0.1
    finally:
        node.destroy_node()
    from glider_gnc.navigation.current_trend import CurrentModelSelector
    node = DeadReckoningNode(context=ros_context, parameter_overrides=[
        Parameter('method', value='slocum'), Parameter('current_model', value='constant')])
    try:
        assert type(node.core.current) is CurrentEstimator
    finally:
        node.destroy_node()
    node = DeadReckoningNode(context=ros_context, parameter_overrides=[Parameter('method', value='slocum')])
    try:      # the default
        assert isinstance(node.core.current, CurrentModelSelector)
    finally:
        node.destroy_node()
    from glider_gnc.navigation.dead_reckoning import default_params
    node = DeadReckoningNode(context=ros_context, parameter_overrides=[
        Parameter('method', value='slocum'), Parameter('current_model', value='auto')])
    try:      # the steady-current test's sample error: the observer's, as default_params says
        assert isinstance(node.core.current, CurrentModelSelector)
        assert (node.params.current.auto_change_std_mps
                == default_params('slocum').current.auto_change_std_mps == 0.05)
    finally:
        node.destroy_node()
    with pytest.raises(ValueError, match='model'):
        DeadReckoningNode(context=ros_context, parameter_overrides=[
            Parameter('method', value='slocum'), Parameter('current_model', value='harmonic')])


def test_a_no_fix_message_is_ignored_quietly_and_a_nan_claimed_fix_is_rejected(ros_context):
    """NO_FIX carries NaN coordinates (no position): not a fix and not a fault; a message that
    claims a fix with a NaN coordinate is rejected and counted."""
    node = DeadReckoningNode(context=ros_context, parameter_overrides=[Parameter('method', value='slocum')])
    try:
        none = convert.navsatfix_msg(None, DATUM)
        assert math.isnan(none.latitude) and node._new_fix(0, none) is None
        assert node.counters['rejected.glider_gps'] == 0
        good = convert.navsatfix_msg([120.0, -40.0, 0.0], DATUM, 2.0, 3.0)
        assert np.allclose(node._new_fix(0, good), [120.0, -40.0], atol=1e-6)
        for field in ('latitude', 'longitude', 'altitude'):
            bad = convert.navsatfix_msg([120.0, -40.0, 0.0], DATUM, 2.0, 3.0)
            setattr(bad, field, math.nan)
            assert node._new_fix(0, bad) is None, field
        assert node.counters['rejected.glider_gps'] == 3
    finally:
        node.destroy_node()
