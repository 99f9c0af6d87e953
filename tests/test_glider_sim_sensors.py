"""Sensor models: IMU/AHRS statistics, pressure transducer, GPS surface fixes, DVL reference."""
import math

import numpy as np
import pytest

from glider_msgs_py.seawater import depth_from_pressure
from glider_sim.sensors.dvl import Dvl
from glider_sim.sensors.gps import Gps, GpsParams
from glider_sim.sensors.imu import Imu, ImuParams
from glider_sim.sensors.noise import GaussMarkov, RandomWalk, RowStreams
from glider_sim.sensors.pressure import PressureParams, PressureSensor


def test_gauss_markov_and_random_walk_statistics():
    rng = np.random.default_rng(3)
    gm = GaussMarkov([1.0, 2.0], 10.0, (4000, 2), rng)
    vals = [gm.step(1.0).copy() for _ in range(10)]
    assert np.allclose(np.std(vals[-1], axis=0), [1.0, 2.0], rtol=0.05)
    lag = np.corrcoef(vals[0][:, 0], vals[-1][:, 0])[0, 1]   # 9 s apart, tau = 10 s
    assert abs(lag - math.exp(-0.9)) < 0.05
    rw = RandomWalk(0.5, (4000, 1), rng)
    for _ in range(100):
        rw.step(0.25)
    assert abs(np.std(rw.value) - 0.5 * math.sqrt(25.0)) < 0.15


def test_imu_at_rest_reads_gravity_up_with_table_3_1_errors():
    p = ImuParams()
    n = 2000
    imu = Imu(n, rate_hz=10.0, params=p, rng=np.random.default_rng(1))
    euler = np.tile([0.1, -0.4, 2.0], (n, 1))
    s = imu.measure(np.zeros((n, 3)), np.zeros((n, 3)), euler)
    g = p.gravity
    expected = [g * math.sin(-0.4), -g * math.cos(-0.4) * math.sin(0.1), -g * math.cos(-0.4) * math.cos(0.1)]
    assert np.allclose(s.specific_force.mean(axis=0), expected, atol=1e-4)
    sig_f = math.sqrt(p.accel_noise_density ** 2 * 10.0 + p.accel_bias_instability ** 2)
    assert np.allclose(s.specific_force.std(axis=0), sig_f, rtol=0.1)
    sig_w = math.sqrt(p.gyro_noise_density ** 2 * 10.0 + p.gyro_bias_instability ** 2)
    assert np.allclose(s.angular_rate.std(axis=0), sig_w, rtol=0.1)
    err = s.euler - euler
    assert np.allclose(np.sqrt((err ** 2).mean(axis=0)),
                       [p.attitude_rms_rad, p.attitude_rms_rad, p.heading_rms_rad], rtol=0.1)
    assert np.allclose(np.diag(s.euler_cov), [p.attitude_rms_rad ** 2] * 2 + [p.heading_rms_rad ** 2])
    # the gyro bias is slow: averaging 10 min of one IMU leaves the bias, near 8 deg/h
    one = Imu(1, rate_hz=10.0, rng=np.random.default_rng(5))
    rates = np.array([one.measure(np.zeros(3), np.zeros(3), np.zeros(3)).angular_rate[0] for _ in range(6000)])
    bias = rates.mean(axis=0)
    assert np.all(np.abs(bias) < 5 * p.gyro_bias_instability) and np.any(np.abs(bias) > 1e-6)


def test_imu_is_reproducible_per_seed_and_heading_wraps():
    a = Imu(1, rng=np.random.default_rng(9)).measure(np.zeros(3), np.zeros(3), [0, 0, math.pi - 1e-6])
    b = Imu(1, rng=np.random.default_rng(9)).measure(np.zeros(3), np.zeros(3), [0, 0, math.pi - 1e-6])
    assert np.array_equal(a.specific_force, b.specific_force) and np.array_equal(a.euler, b.euler)
    assert np.all(a.euler[:, 2] < math.pi) and np.all(a.euler[:, 2] >= -math.pi)


def test_pressure_is_absolute_quantised_and_inverts_to_depth():
    p = PressureParams()
    sensor = PressureSensor(500, p, np.random.default_rng(2))
    depth = np.linspace(0.0, 200.0, 500)
    pa = sensor.measure(depth)
    assert np.allclose(pa / p.resolution_pa, np.round(pa / p.resolution_pa))
    err = depth_from_pressure(pa) - depth
    assert abs(err.std() - math.sqrt(p.variance_pa2) / (1025 * 9.81)) < 0.01
    assert np.all(np.abs(err) < 0.2)
    above = sensor.measure(np.full(500, -0.5))
    assert abs(depth_from_pressure(above).mean()) < 0.01      # atmosphere above the water
    assert sensor.measure(np.full(500, 1e4)).max() == p.full_scale_pa


def test_gps_fixes_only_after_time_to_fix_at_the_surface():
    gps = Gps(2, rate_hz=1.0, params=GpsParams(time_to_fix_s=30.0), rng=np.random.default_rng(4))
    pos = np.array([[100.0, -50.0, 0.1], [0.0, 0.0, 20.0]])
    fixes, errs = [], []
    for k in range(120):
        up = np.array([k >= 10, False])
        fix, meas = gps.measure(pos, up)
        fixes.append(fix)
        errs.append(meas[0] - [100.0, -50.0, 0.0])
    fixes = np.array(fixes)
    assert not fixes[:, 1].any()
    first = np.argmax(fixes[:, 0])
    assert first == 10 + 29 and fixes[first:, 0].all()        # 30 s at the surface (1 Hz)
    e = np.array(errs)[first:]
    assert 0.3 < np.std(e[:, 0]) < 6.0 and np.abs(e[:, :2]).max() < 15.0
    # diving again resets the timer
    fix, _ = gps.measure(pos, np.array([False, False]))
    assert not fix.any() and gps.surfaced_s[0] == 0.0


def test_dvl_accuracy_follows_table_3_2_and_is_invalid_at_the_surface():
    dvl = Dvl(4000, rng=np.random.default_rng(6))
    v = np.tile([0.45, 0.02, 0.05], (4000, 1))
    valid, meas, std = dvl.measure(v, np.zeros(4000, dtype=bool))
    assert valid.all()
    assert np.allclose(meas.std(axis=0), 0.01 * np.abs(v[0]) + 0.001, rtol=0.1)
    assert np.allclose(meas.mean(axis=0), v[0], atol=3e-4)
    valid, _, _ = dvl.measure(v, np.ones(4000, dtype=bool))
    assert not valid.any()


def test_each_vehicle_of_a_batch_sees_the_noise_of_a_model_of_its_own():
    """IMUs, pressure sensors and GPSs of three vehicles on RowStreams (vehicles 0 and 1 share a
    seed) = three one-vehicle models with those seeds, whatever each vehicle's inputs."""
    rng = np.random.default_rng(7)
    accel, omega = rng.normal(size=(3, 3)), rng.normal(size=(3, 3)) * 0.1
    euler = rng.normal(size=(3, 3)) * 0.3
    depth = np.array([0.0, 12.0, 55.0])
    seeds = (42, 42, 5)

    def streams(offset):
        gens = {s: np.random.default_rng(s + offset) for s in set(seeds)}
        return RowStreams([gens[s] for s in seeds])
    batch = (Imu(3, 10.0, rng=streams(0)), PressureSensor(3, rng=streams(1)),
             Gps(3, 1.0, rng=streams(2)))
    own = [(Imu(1, 10.0, rng=np.random.default_rng(s)),
            PressureSensor(1, rng=np.random.default_rng(s + 1)),
            Gps(1, 1.0, rng=np.random.default_rng(s + 2))) for s in seeds]
    up = np.array([True, False, True])
    for _ in range(40):
        s = batch[0].measure(accel, omega, euler)
        p = batch[1].measure(depth)
        fix, pos = batch[2].measure(np.column_stack([depth, depth, depth]), up)
        for i, (imu, pressure, gps) in enumerate(own):
            one = imu.measure(accel[i], omega[i], euler[i])
            np.testing.assert_array_equal(s.specific_force[i], one.specific_force[0])
            np.testing.assert_array_equal(s.euler[i], one.euler[0])
            assert p[i] == pressure.measure(depth[i:i + 1])[0]
            f1, p1 = gps.measure(np.full((1, 3), depth[i]), up[i:i + 1])
            assert fix[i] == f1[0]
            np.testing.assert_array_equal(pos[i], p1[0])
    assert not np.array_equal(s.specific_force[0], s.specific_force[1])   # inputs differ
    with pytest.raises(ValueError, match='streams of 3 vehicles'):
        streams(0).standard_normal((2, 3))


def test_row_streams_buffer_normals_in_order_and_refuse_mixing():
    gens = [np.random.default_rng(3), np.random.default_rng(4)]
    rs = RowStreams(gens, block=5)                  # refills inside the draws below
    got = np.concatenate([rs.standard_normal((2, k)) for k in (3, 1, 4, 2, 7)], axis=1)
    for i, seed in enumerate((3, 4)):
        np.testing.assert_array_equal(got[i], np.random.default_rng(seed).standard_normal(17))
    with pytest.raises(RuntimeError, match='out of order'):
        rs.random(2)
    uniform = RowStreams([np.random.default_rng(5)] * 3).random((3, 2))
    np.testing.assert_array_equal(uniform, np.tile(np.random.default_rng(5).random(2), (3, 1)))
