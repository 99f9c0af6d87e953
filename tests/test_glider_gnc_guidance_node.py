"""GuidanceNode in-process: lockstep references from a scripted navigation estimate and GPS."""
import math
import time

import numpy as np
import pytest
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PointStamped, PoseStamped
from nav_msgs.msg import Path
from sensor_msgs.msg import JointState

from glider_msgs_py import convert, qos, topics
from glider_msgs_py.clock_node import ClockOwner
from glider_msgs_py.geodesy import Datum
from glider_msgs_py.lockstep import LockstepNode
from glider_msgs_py.stamps import NS_PER_S, stamp_ns
from glider_gnc.guidance_node import GuidanceNode

DATUM = Datum(59.9, 10.7)
TICK = 0.5


def scripted(t):
    """Navigation (north, east, depth) and GPS availability of a glider flying north 3 m east
    of the path at 1 m/s, surfacing after t = 25 s (at the surface at 30 s), a fix from 32 s."""
    if t <= 25.0:
        return (t, 3.0, 20.0), False
    depth = max(0.0, 20.0 - 4.0 * (t - 25.0))
    return (25.0, 3.0, depth), t >= 32.0


class ScriptedNavigation(LockstepNode):
    """Stands in for the sensors, the navigation and the autopilot: publishes the script, and
    at t = 40 s a new path, then at t = 41 s a NaN estimate; the autopilot status says
    "aborted" from ``abort_at_s`` on (None: never)."""

    abort_at_s = None

    def __init__(self, **kw):
        super().__init__(topics.DEAD_RECKONING, **kw)
        self.add_output('glider_nav_odom', rate_hz=2.0)
        self.add_output('glider_gps', rate_hz=1.0)
        self.add_output('glider_autopilot_status', rate_hz=2.0)
        self.add_step(2.0, self.step, [], ['glider_nav_odom', 'glider_gps', 'glider_autopilot_status'])
        spec = topics.TOPICS['glider_set_path']
        self.set_path_pub = self.create_publisher(Path, spec.name, qos.profile(spec.qos))

    def step(self, t_ns, _):
        t = t_ns / NS_PER_S
        (n, e, d), fix = scripted(t)
        if t == 41.0:
            n = math.nan
        if t == 40.0:
            path = Path()
            path.header.frame_id = 'map'
            for north, east in ((0.0, 0.0), (0.0, 100.0)):
                p = PoseStamped()
                p.pose.position.x, p.pose.position.y = east, north
                path.poses.append(p)
            self.set_path_pub.publish(path)
        aborted = self.abort_at_s is not None and t >= self.abort_at_s
        out = {'glider_nav_odom': convert.odometry_msg((n, e, d), (0, 0, 0), (0, 0, 0), (0, 0, 0)),
               'glider_autopilot_status': _status_msg(aborted)}
        if t_ns % NS_PER_S == 0:
            out['glider_gps'] = convert.navsatfix_msg((n, e, 0.0) if fix else None, DATUM, 3.0)
        return out


def _status_msg(aborted):
    return convert.joint_state_msg('glider_autopilot_status', position=[float(aborted)])


class Listener(Node):
    def __init__(self, **kw):
        super().__init__('listener', **kw)
        self.refs, self.xts, self.diags, self.paths = [], [], [], []
        for key, cls, store in (('glider_reference', JointState, self.refs),
                                ('glider_cross_track', PointStamped, self.xts),
                                ('glider_path', Path, self.paths),
                                ('diagnostics', DiagnosticArray, self.diags)):
            spec = topics.TOPICS[key]
            self.create_subscription(cls, spec.name, store.append, qos.profile(spec.qos))


def run_graph(context, duration_s, params, abort_at_s=None):
    kw = {'context': context}
    tick = [Parameter('lockstep_tick_s', value=TICK)]
    clock = ClockOwner(parameter_overrides=[
        Parameter('duration_s', value=duration_s), Parameter('step_s', value=TICK),
        Parameter('expected_nodes', value=[topics.GUIDANCE, topics.DEAD_RECKONING])], **kw)
    guidance = GuidanceNode(parameter_overrides=tick + params, **kw)
    scripted = ScriptedNavigation(parameter_overrides=tick, **kw)
    scripted.abort_at_s = abort_at_s
    nodes = [scripted, guidance, Listener(**kw), clock]
    ex = EventsExecutor(context=context)
    for n in nodes:
        ex.add_node(n)
    deadline = time.monotonic() + 60.0
    while not clock.finished and not clock.failure and time.monotonic() < deadline:
        ex.spin_once(timeout_sec=0.05)
    end = time.monotonic() + 0.5
    while time.monotonic() < end:            # let the last messages and diagnostics in
        ex.spin_once(timeout_sec=0.05)
    assert clock.finished, clock.failure
    listener = nodes[2]
    for n in nodes:
        ex.remove_node(n)
        n.destroy_node()
    return guidance, listener


@pytest.mark.slow
def test_guidance_node_follows_the_script(ros_context):
    params = [Parameter('law', value='los'), Parameter('lookahead_m', value=6.0),
              Parameter('acceptance_radius_m', value=5.0), Parameter('fix_settle_s', value=3.0),
              Parameter('waypoints_north_m', value=[0.0, 30.0, 30.0]),
              Parameter('waypoints_east_m', value=[0.0, 0.0, 40.0]),
              Parameter('depth_min_m', value=4.0), Parameter('depth_max_m', value=50.0),
              Parameter('pitch_abs_deg', value=22.0)]
    guidance, ls = run_graph(ros_context, 45.0, params)
    stamps = [stamp_ns(m) / NS_PER_S for m in ls.refs]
    assert stamps == [float(k) for k in range(46)]              # one per second, every second
    ref = {s: convert.joint_state_values(m, 'glider_reference') for s, m in zip(stamps, ls.refs)}
    xt = {stamp_ns(m) / NS_PER_S: m.point for m in ls.xts}
    # t = 10 s: 3 m east of a northbound leg, LOS: psi = -atan(3/6), yaw ENU = pi/2 - psi
    yaw, pitch, dmin, dmax, surface = ref[10.0]
    assert yaw == pytest.approx(math.pi / 2 + math.atan(0.5))
    assert pitch == pytest.approx(math.radians(22.0))
    assert (dmin, dmax, surface) == (4.0, 50.0, 0.0)
    assert (xt[10.0].x, xt[10.0].y, xt[10.0].z) == pytest.approx((10.0, -3.0, 1.0))
    # the script stops 5.83 m from waypoint 1, outside R = 5 m and short of it along the
    # track: the glider never reached it and must still be cycling
    assert ref[25.0][4] == 0.0 and ref[39.0][4] == 0.0
    states = [kv.value for a in ls.diags for st in a.status if st.name == topics.GUIDANCE
              for kv in st.values if kv.key == 'state']
    assert states and states[0] == 'DIVING'
    # the set_path at t = 40 s replaced the path (latched path re-published, leg east from 0,0)
    assert len(ls.paths) >= 2
    new = ls.paths[-1]
    assert [(p.pose.position.x, p.pose.position.y) for p in new.poses] == [(0.0, 0.0), (100.0, 0.0)]
    assert xt[42.0].x == pytest.approx(3.0) and xt[42.0].y == pytest.approx(25.0)
    # the NaN estimate at t = 41 s was rejected and counted, the reference still came
    assert guidance.counters['rejected.glider_nav_odom'] == 1
    assert 41.0 in ref and np.all(np.isfinite(ref[41.0]))


@pytest.mark.slow
def test_guidance_node_surfaces_waits_for_the_fix_and_dives_on(ros_context):
    params = [Parameter('acceptance_radius_m', value=6.0), Parameter('fix_settle_s', value=3.0),
              Parameter('waypoints_north_m', value=[24.0, 24.0]),
              Parameter('waypoints_east_m', value=[0.0, 50.0]),
              Parameter('path_origin', value='start')]
    _, ls = run_graph(ros_context, 38.0, params)
    ref = {stamp_ns(m) / NS_PER_S: convert.joint_state_values(m, 'glider_reference')
           for m in ls.refs}
    events = [{kv.key: kv.value for kv in st.values} for a in ls.diags for st in a.status
              if st.name == topics.GUIDANCE]
    tr = [(e['from'], e['to'], float(e['t_s'])) for e in events if e.get('event') == 'transition']
    # the first leg runs from the first estimate (0, 3) to (24, 0): within 6 m at t = 19 s
    assert tr[0] == ('DIVING', 'SURFACING', 19.0)
    assert ref[18.0][4] == 0.0 and ref[19.0][4] == 1.0
    assert tr[1:] == [('SURFACING', 'AWAITING_FIX', 30.0), ('AWAITING_FIX', 'REINIT', 32.0),
                      ('REINIT', 'DIVING', 35.0)]
    assert ref[37.0][4] == 0.0
    # heading towards waypoint 2 (east) while diving again: yaw near 0 (ENU east)
    assert abs(ref[37.0][0]) < math.radians(60.0)
    path = ls.paths[0]
    assert [(p.pose.position.x, p.pose.position.y) for p in path.poses] == [
        (3.0, 0.0), (0.0, 24.0), (50.0, 24.0)]


def _nav(n, e, d):
    return convert.odometry_msg((n, e, d), (0, 0, 0), (0, 0, 0), (0, 0, 0))


def test_single_waypoint_path_starts_at_the_first_estimate_and_bad_parameters_are_named(
        ros_context):
    node = GuidanceNode(context=ros_context, parameter_overrides=[
        Parameter('waypoints_north_m', value=[100.0]), Parameter('waypoints_east_m', value=[0.0]),
        Parameter('law', value='los'), Parameter('lookahead_m', value=10.0)])
    try:
        out = node.step(0, {'glider_nav_odom': _nav(0.0, 10.0, 0.0),
                            'glider_gps': convert.navsatfix_msg(None, DATUM)})
        np.testing.assert_allclose(node.guidance.waypoints[0], [[0.0, 10.0], [100.0, 0.0]])
        point = out['glider_cross_track'].point
        assert (point.x, point.y, point.z) == pytest.approx((0.0, 0.0, 1.0), abs=1e-12)
        yaw = convert.joint_state_values(out['glider_reference'], 'glider_reference')[0]
        assert yaw == pytest.approx(math.pi / 2 - math.atan2(-10.0, 100.0))
    finally:
        node.destroy_node()
    for bad, match in (([Parameter('law', value='pure')], 'law'),
                       ([Parameter('waypoints_north_m', value=[0.0, 1.0])], 'same length'),
                       ([Parameter('path_origin', value='here')], 'path_origin'),
                       ([Parameter('depth_min_m', value=80.0)], 'depth_min_m')):
        with pytest.raises(ValueError, match=match):
            GuidanceNode(context=ros_context, parameter_overrides=bad)


@pytest.mark.slow
def test_the_autopilots_abort_ends_the_mission_one_status_later(ros_context):
    params = [Parameter('waypoints_north_m', value=[0.0, 500.0]),
              Parameter('waypoints_east_m', value=[0.0, 0.0])]
    _, ls = run_graph(ros_context, 20.0, params, abort_at_s=12.5)
    ref = {stamp_ns(m) / NS_PER_S: convert.joint_state_values(m, 'glider_reference')
           for m in ls.refs}
    assert ref[12.0][4] == 0.0                       # the 12.5 s status is read at 13 s (delayed)
    assert all(ref[t][4] == 1.0 for t in range(13, 21))
    events = [(st.level, st.message) for a in ls.diags for st in a.status
              if st.name == topics.GUIDANCE
              and any(kv.key == 'to' and kv.value == 'ABORTED' for kv in st.values)]
    assert events == [(DiagnosticStatus.ERROR, 'DIVING -> ABORTED: autopilot aborted to the '
                       'surface (the reason is in its /diagnostics)')]


def test_an_aborted_status_is_read_and_a_malformed_one_counted(ros_context):
    node = GuidanceNode(context=ros_context, parameter_overrides=[
        Parameter('waypoints_north_m', value=[0.0, 500.0]), Parameter('waypoints_east_m', value=[0.0, 0.0]),
        Parameter('start_with_fix', value=False)])
    try:
        nav = {'glider_nav_odom': _nav(10.0, 2.0, 30.0), 'glider_gps': convert.navsatfix_msg(None, DATUM)}
        bad = JointState(name=['something'], position=[1.0])
        for k, status in enumerate((None, _status_msg(False), bad, _status_msg(math.nan))):
            ref = convert.joint_state_values(node.step(k * NS_PER_S, {
                **nav, 'glider_autopilot_status': status})['glider_reference'], 'glider_reference')
            assert ref[4] == 0.0 and node.diagnostic_values()['state'] == 'DIVING'
        assert node.counters['rejected.glider_autopilot_status'] == 2
        ref = convert.joint_state_values(node.step(4 * NS_PER_S, {
            **nav, 'glider_autopilot_status': _status_msg(True)})['glider_reference'], 'glider_reference')
        assert ref[4] == 1.0 and node.diagnostic_values()['state'] == 'ABORTED'
    finally:
        node.destroy_node()


def test_a_no_fix_message_is_no_fix_without_a_warning_and_a_nan_claimed_fix_is_counted(ros_context):
    node = GuidanceNode(context=ros_context, parameter_overrides=[
        Parameter('waypoints_north_m', value=[0.0, 500.0]), Parameter('waypoints_east_m', value=[0.0, 0.0])])
    try:
        none = convert.navsatfix_msg(None, DATUM)
        assert math.isnan(none.latitude) and not node._has_fix(none)
        assert node.counters['rejected.glider_gps'] == 0
        assert node._has_fix(convert.navsatfix_msg([10.0, 0.0, 0.0], DATUM, 3.0))
        bad = convert.navsatfix_msg([10.0, 0.0, 0.0], DATUM, 3.0)
        bad.latitude = math.nan
        assert not node._has_fix(bad) and node.counters['rejected.glider_gps'] == 1
    finally:
        node.destroy_node()
