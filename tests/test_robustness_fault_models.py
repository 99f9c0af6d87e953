"""The fault models and checks without ROS: sensor-fault windows and spikes, the depth gate,
the fault injector's specs, the IMU gap convention."""
import math

import numpy as np
import pytest

from glider_gnc.navigation.depth_gate import DepthGate, DepthGateParams
from glider_msgs_py import convert
from glider_msgs_py.fault_spec import FaultSpecError, parse
from glider_msgs_py.sensor_validity import imu_gap_msg, imu_valid, navsatfix_corrupt, navsatfix_has_fix
from glider_sim.sensors.faults import FaultWindows, PressureSpikes, SpikeParams


def test_fault_windows_from_a_flat_parameter_list():
    w = FaultWindows.from_flat([60, 90, 200.5, 201])
    assert w.windows == ((60.0, 90.0), (200.5, 201.0)) and w.total_s == pytest.approx(30.5)
    assert w.active(60.0) and w.active(89.99) and not w.active(90.0) and not w.active(59.9)
    assert not FaultWindows.from_flat([]).active(0.0)
    with pytest.raises(ValueError, match='pairs'):
        FaultWindows.from_flat([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match='0 <= start < end'):
        FaultWindows.from_flat([5.0, 4.0])
    with pytest.raises(ValueError, match='0 <= start < end'):
        FaultWindows.from_flat([1.0, math.inf])


def test_pressure_spikes_at_their_times_and_at_random():
    rng = np.random.default_rng(4)
    spikes = PressureSpikes(3, 0.5, SpikeParams(times_s=(10.0,), magnitude_pa=2e5), rng, 3e6)
    p = np.full(3, 3e5)
    out, hit = spikes.apply(9.5, p)
    assert not hit.any() and np.array_equal(out, p)
    out, hit = spikes.apply(10.0, p)
    assert hit.all() and np.allclose(np.abs(out - p), 2e5)
    spikes = PressureSpikes(1000, 0.5, SpikeParams(probability=0.05), np.random.default_rng(5), 3e6)
    _, hit = spikes.apply(1.0, np.full(1000, 1.5e5))
    assert 20 < hit.sum() < 90                                     # ~50 of 1000
    low = PressureSpikes(1, 0.5, SpikeParams(times_s=(1.0,), magnitude_pa=5e6), np.random.default_rng(1), 3e6)
    out, _ = low.apply(1.0, np.array([1e5]))
    assert 0.0 <= out[0] <= 3e6                                     # saturated to the range
    with pytest.raises(ValueError, match='probability'):
        SpikeParams(probability=1.5)


def test_depth_gate_rejects_spikes_and_carries_the_depth_on():
    gate = DepthGate(1)
    depth = [10.0 + 0.2 * 0.5 * k for k in range(12)]              # 0.2 m/s descent, 2 Hz
    depth[5] += 20.0                                               # a spike
    depth[8] = math.nan                                            # a bad sample
    used, rejected = [], []
    for k, z in enumerate(depth):
        u, r = gate.update(0.5 * k, np.array([z]))
        used.append(u[0])
        rejected.append(r[0])
    assert rejected == [False] * 5 + [True] + [False] * 2 + [True] + [False] * 3
    assert used[5] == pytest.approx(10.5, abs=1e-9)                # carried on at 0.2 m/s
    assert used[8] == pytest.approx(10.8, abs=1e-9)


def test_depth_gate_relocks_onto_a_persistent_level():
    gate = DepthGate(1, DepthGateParams(relock_samples=3))
    gate.update(0.0, np.array([50.0]))                             # locked onto a bad first sample
    flags = [gate.update(0.5 * k, np.array([5.0]))[1][0] for k in range(1, 5)]
    assert flags == [True, True, False, False]
    with pytest.raises(ValueError):
        DepthGateParams(max_rate_mps=0.0)


def test_fault_specs_parse_apply_and_name_their_errors():
    from sensor_msgs.msg import JointState, NavSatFix

    spec = parse('glider_actuator_command 40 42 position[2]=inf position[0]=-1', {'glider_actuator_command'})
    assert spec.active(40.0) and spec.active(41.9) and not spec.active(42.0)
    msg = JointState(name=['a', 'b', 'c'], position=[0.4, 0.0, 0.1])
    spec.apply(msg)
    assert math.isinf(msg.position[2]) and msg.position[0] == -1.0
    fix = NavSatFix()
    parse('glider_gps 1 2 status.status=0 latitude=nan').apply(fix)
    assert fix.status.status == 0 and math.isnan(fix.latitude)
    for bad, match in (('glider_imu 1 2', 'expected'), ('nope 1 2 x=1', 'not a lockstep topic'),
                       ('glider_imu 0 2 x=1', '0 < START_S'), ('glider_imu 1 2 x=abc', 'not a number'),
                       ('glider_imu 1 2 x', 'FIELD=VALUE'), ('glider_imu 1 2 a..b=1', 'field path')):
        with pytest.raises(FaultSpecError, match=match):
            parse(bad, {'glider_imu'})
    with pytest.raises(FaultSpecError, match='no field'):
        parse('glider_gps 1 2 lattitude=1').apply(NavSatFix())
    with pytest.raises(FaultSpecError, match='integer'):
        parse('glider_gps 1 2 status.status=0.5').apply(NavSatFix())
    with pytest.raises(FaultSpecError, match='beyond'):
        parse('glider_actuator_command 1 2 position[5]=1').apply(JointState(position=[1.0]))


def test_imu_gap_convention():
    gap = imu_gap_msg()
    assert not imu_valid(gap)
    assert all(math.isfinite(v) for v in (gap.orientation.w, gap.angular_velocity.x,
                                          gap.linear_acceleration.z))
    sample = convert.imu_msg([0.1, 0.2, 0.3], [0.0, 0.0, 0.0], [0.0, 0.0, -9.8],
                             np.eye(3), np.eye(3), np.eye(3))
    assert imu_valid(sample)
    assert imu_valid(convert.imu_msg([0.0] * 3, [0.0] * 3, [0.0] * 3))   # no attitude covariance given
    fix = convert.navsatfix_msg([10.0, 5.0, 0.0], convert.Datum(59.9, 10.7), 2.5, 5.0)
    assert navsatfix_has_fix(fix) and not navsatfix_has_fix(convert.navsatfix_msg(None, convert.Datum(59.9, 10.7)))


def test_navsatfix_nan_marks_no_fix_and_is_corrupt_only_in_a_claimed_fix():
    datum = convert.Datum(59.9, 10.7)
    none = convert.navsatfix_msg(None, datum)
    assert math.isnan(none.latitude) and math.isnan(none.longitude) and math.isnan(none.altitude)
    assert not navsatfix_has_fix(none) and not navsatfix_corrupt(none)     # the mark, not a fault
    fix = convert.navsatfix_msg([10.0, 5.0, 0.0], datum, 2.5, 5.0)
    assert navsatfix_has_fix(fix) and not navsatfix_corrupt(fix)
    for field in ('latitude', 'longitude', 'altitude'):
        bad = convert.navsatfix_msg([10.0, 5.0, 0.0], datum, 2.5, 5.0)
        setattr(bad, field, math.nan)
        assert navsatfix_corrupt(bad), field                               # a claimed fix: reported
    # the injector's GPS denial (the fault_spec example) is a proper no-fix message
    denied = convert.navsatfix_msg([10.0, 5.0, 0.0], datum, 2.5, 5.0)
    parse('glider_gps 0.1 300 status.status=-1 latitude=nan longitude=nan altitude=nan').apply(denied)
    assert not navsatfix_has_fix(denied) and not navsatfix_corrupt(denied)
